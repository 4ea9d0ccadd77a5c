"""``bimanual serve``: the script server (thesis 6.2, TOP script server and TOP Command GUI).

One process owns one simulated robot and its world and serves an HTTP JSON API (runs,
validation, elementary operations, the world, live step events) and, at /, the command
page: a script editor validated as you type, Run / Cancel, the queue, the step table,
the live 3-D view and the per-arm timeline. The API's description: /openapi.json.

  bimanual serve                               # http://127.0.0.1:8765/, scripts under tasks/
  curl -s localhost:8765/api/health
  curl -s -X POST localhost:8765/api/runs -H 'Content-Type: application/json' \\
       -d '{"script": "scene \\"scenes/crossing.yaml\\"\\nhome\\n", "path": "mine.task"}'
"""

from __future__ import annotations

import argparse
import ipaddress
import sys
from pathlib import Path

from executor.argtypes import PROJECT

DEFAULT_ROOT = PROJECT / "tasks"
DEFAULT_SCENE = "scenes/dlr_logo.yaml"


def add_parser(sub) -> None:
    p = sub.add_parser("serve", help="serve the robot: HTTP API, live events and the command page", description=__doc__,
                       formatter_class=argparse.RawDescriptionHelpFormatter)  # fmt: skip
    p.add_argument("--host", default="127.0.0.1", help="address to bind [default: 127.0.0.1, this machine only]")
    p.add_argument("--port", type=int, default=8765, help="port [default: 8765; 0: any free one, printed]")
    p.add_argument(
        "--root", default=str(DEFAULT_ROOT), help="scripts, scenes and includes must lie under it [default: the project's tasks/]"
    )
    p.add_argument(
        "--scene",
        default=None,
        help="the world at start-up, relative to --root [default: the world the last run left, kept in --state; "
        "scenes/dlr_logo.yaml where there is none]",
    )
    p.add_argument(
        "--state",
        default=None,
        help="folder of the run history and the world (each run's record, events, report and trajectory): a restarted "
        "server lists the earlier runs and goes on from the world [default: ROOT/.bimanual-serve]",
    )
    p.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    import socket

    import uvicorn

    from executor.errors import UsageError
    from executor.serve.api import create_app
    from executor.serve.service import Conflict, RobotService
    from robots.spec import DEFAULT_ROBOT

    root = Path(args.root)
    if not root.is_dir():
        raise UsageError(f"--root {root}: not a folder")
    if not 0 <= args.port <= 65535:
        raise UsageError("--port must be 0..65535")
    try:
        loopback = ipaddress.ip_address(args.host).is_loopback
    except ValueError:
        loopback = args.host == "localhost"
    if not loopback:
        print(f"warning: serving on {args.host}: anyone who can reach it can run scripts on this robot", file=sys.stderr)
    sock = socket.socket(socket.AF_INET6 if ":" in args.host else socket.AF_INET, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    # accepted connections inherit it: without, a keep-alive response waits ~40 ms for the
    # client's delayed ACK (asyncio sets it only on sockets it creates itself)
    sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
    try:
        sock.bind((args.host, args.port))
    except OSError as exc:
        raise UsageError(f"cannot listen on {args.host}:{args.port}: {exc.strerror or exc}") from None
    sock.listen(128)  # connections wait in the backlog until the server's loop takes them
    # the service (and its warm run process) only once the port is ours: a refused bind starts nothing
    try:
        service = RobotService(root, args.scene, state=Path(args.state) if args.state else None)
        if service.world is None:  # no --scene and nothing stored: the default world
            service.reset(DEFAULT_SCENE)
    except Conflict as exc:
        sock.close()
        raise UsageError(f"--scene: {exc}") from None
    except OSError as exc:
        sock.close()
        raise UsageError(f"--state: {exc.strerror or exc}") from None
    port = sock.getsockname()[1]
    print(f"bimanual serve: http://{args.host}:{port}/ (the API: /openapi.json); scripts under {root.resolve()}; Ctrl-C stops", flush=True)
    earlier = len(service.runs)
    restored = f"; {service.restored}" if service.restored else ""
    print(f"  state: {service.store.directory} ({earlier} earlier run{'s' if earlier != 1 else ''}{restored})", file=sys.stderr, flush=True)
    config = uvicorn.Config(create_app(service, service.world.spec.name if service.world else DEFAULT_ROBOT), log_level="warning")
    server = uvicorn.Server(config)
    try:
        server.run(sockets=[sock])
    finally:
        service.close()
    return 0
