"""Files that are not what they claim (issue 10.1, 10.16): binary, Latin-1, BOM, CRLF, oversized.

Every loader gives one `error:` line with the file (and the byte offset for bad bytes)
and exit 1, never a traceback; a BOM and CRLF line ends are accepted.
"""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from dsl.errors import DSLError
from dsl.parser import parse_file
from executor.cli import main
from robots.errors import InputFileError
from robots.scene import load_scene
from robots.spec import ROBOTS_DIR, load_robot
from robots.textio import MAX_TEXT_BYTES

ROOT = Path(__file__).resolve().parent.parent
CROSSING = (ROOT / "tasks" / "crossing.task").read_text()


@pytest.fixture
def workdir(tmp_path):
    shutil.copytree(ROOT / "tasks" / "scenes", tmp_path / "scenes")
    return tmp_path


def _validate(capsys, path) -> tuple[int, list[str]]:
    code = main(["validate", str(path)])
    return code, [line for line in capsys.readouterr().err.splitlines() if "error:" in line]


def test_bom_and_crlf_task_is_valid(workdir, capsys):
    task = workdir / "crlf.task"
    task.write_bytes(b"\xef\xbb\xbf" + CROSSING.replace("\n", "\r\n").encode())
    code, err = _validate(capsys, task)
    assert code == 0, err


def test_bom_and_crlf_scene_loads(workdir):
    scene = workdir / "scenes" / "crossing.yaml"
    scene.write_bytes(b"\xef\xbb\xbf" + scene.read_bytes().replace(b"\n", b"\r\n"))
    assert load_scene(scene).name == "crossing"


@pytest.mark.parametrize(
    "data, offset",
    [
        (CROSSING.replace("Thesis", "Th\xe8se").encode("latin-1"), CROSSING.index("Thesis") + 2),
        (b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR", 0),
        (b'scene "a.yaml"\n\x00\x01\x02', 15),
    ],
    ids=["latin1", "png", "nul"],
)
def test_non_utf8_task(workdir, capsys, data, offset):
    task = workdir / "bad.task"
    task.write_bytes(data)
    code, err = _validate(capsys, task)
    assert code == 1
    assert len(err) == 1 and err[0].startswith(f"{task}:1:1: error: not "), err
    assert f"offset {offset}" in err[0]


def test_non_utf8_scene(workdir, capsys):
    scene = workdir / "scenes" / "crossing.yaml"
    scene.write_bytes(scene.read_bytes().replace(b"Thesis", "Th\xe8se".encode("latin-1")))
    (workdir / "t.task").write_text(CROSSING)
    code, err = _validate(capsys, workdir / "t.task")
    assert code == 1 and len(err) == 1 and err[0].startswith(f"error: {scene}: not UTF-8 text: byte 0xe8 at offset 4"), err


def test_non_utf8_profile(tmp_path):
    profile = tmp_path / "profile.yaml"
    profile.write_bytes((ROBOTS_DIR / "justin" / "profile.yaml").read_bytes() + b"\n# \xff\n")
    with pytest.raises(InputFileError, match=r"not UTF-8 text: byte 0xff at offset \d+"):
        load_robot(profile)


def test_oversized_task(workdir, capsys):
    task = workdir / "big.task"
    task.write_text(CROSSING + "# padding\n" * (MAX_TEXT_BYTES // 10 + 1))
    code, err = _validate(capsys, task)
    assert code == 1 and len(err) == 1 and "larger than 1,000,000 bytes" in err[0], err


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.binary(max_size=400), prefix=st.sampled_from([b"", CROSSING.encode()[:200], b"objects:\n  - "]))
def test_random_bytes_to_every_loader(tmp_path, data, prefix):
    path = tmp_path / "fuzz.yaml"
    path.write_bytes(prefix + data)
    for load, errors in ((load_scene, InputFileError), (load_robot, InputFileError), (parse_file, DSLError)):
        try:
            load(path)
        except errors as exc:
            assert str(exc).strip()
            for line in str(exc).splitlines():
                assert "Traceback" not in line


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.binary(min_size=1, max_size=300))
def test_random_bytes_through_the_cli(workdir, capsys, data):
    task = workdir / "fuzz.task"
    task.write_bytes(data)
    code = main(["validate", str(task)])
    err = capsys.readouterr().err
    assert code in (0, 1)
    if code == 1:
        assert re.match(r"^(error: |\S+:\d+:\d+: error: )", err), err
