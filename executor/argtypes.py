"""Argument types for the command line: a bad number is a usage error (exit 2), never a traceback."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

#: the project's folder: defaults that name its files work from any working directory
PROJECT = Path(__file__).resolve().parent.parent


def positive_int(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
    if v < 1:
        raise argparse.ArgumentTypeError(f"{v} must be at least 1")
    return v


def _number(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None


def positive_float(text: str) -> float:
    v = _number(text)
    if not math.isfinite(v) or v <= 0:
        raise argparse.ArgumentTypeError(f"{text} must be a positive number")
    return v


def fraction(text: str) -> float:
    v = _number(text)
    if not 0.0 <= v <= 1.0:
        raise argparse.ArgumentTypeError(f"{text} must lie in 0..1")
    return v


def int_list(text: str) -> list[int]:
    """'100,1000,10000' -> [100, 1000, 10000], each at least 1."""
    out = [positive_int(t.strip()) for t in text.split(",") if t.strip()]
    if not out:
        raise argparse.ArgumentTypeError("give at least one number, e.g. 100,1000")
    return out
