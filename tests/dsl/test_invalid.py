"""Every script under invalid/ holds one mistake; validate reports exactly it, with exit code 1."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from executor.cli import main

INVALID = sorted((Path(__file__).parent / "invalid").glob("*.task"))


def test_at_least_30_cases():
    assert len(INVALID) >= 30


@pytest.mark.parametrize("path", INVALID, ids=[p.stem for p in INVALID])
def test_invalid_script(path, capsys):
    expect = path.with_suffix(".expect").read_text().strip()
    pos, message = expect.split(": ", 1)
    code = main(["validate", str(path)])
    err = capsys.readouterr().err
    assert code == 1
    assert "Traceback" not in err
    errors = [line for line in err.splitlines() if re.match(r"^\S+:\d+:\d+: error: ", line)]
    assert len(errors) == 1, err
    assert errors[0].startswith(f"{path}:{pos}: error: "), errors[0]
    assert message in errors[0], errors[0]
    assert "^" in err  # the caret under the source line


@pytest.mark.parametrize("path", INVALID[:5], ids=[p.stem for p in INVALID[:5]])
def test_invalid_script_json(path, capsys):
    import json

    assert main(["validate", str(path), "--json"]) == 1
    out = json.loads(capsys.readouterr().out)
    assert out["valid"] is False and len(out["errors"]) == 1
    line, col = map(int, path.with_suffix(".expect").read_text().split(":")[:2])
    assert (out["errors"][0]["line"], out["errors"][0]["col"]) == (line, col)
