"""What the two command lines (render_main, compare_main) share: timed progress lines, the
scene list, and a main() that turns failures into exit codes."""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable
from typing import TextIO

from . import DEFAULT, DESCRIPTIONS

_t0 = time.perf_counter()


class Failure(Exception):
    """A step failed; the message says which and why."""


def elapsed() -> float:
    """Seconds since the command started."""
    return time.perf_counter() - _t0


def progress(message: str, stream: TextIO | None = None) -> None:
    """A line with the seconds since start (stdout by default)."""
    print(f"[{elapsed():6.1f}s] {message}", file=stream or sys.stdout,
          flush=True)


def list_scenes() -> None:
    width = max(map(len, DESCRIPTIONS))
    for name, text in DESCRIPTIONS.items():
        mark = "  (default)" if name == DEFAULT else ""
        print(f"{name:<{width}}  {text}{mark}")


def main(prog: str, parse_args: Callable[[list[str] | None], argparse.Namespace],
         run: Callable[[argparse.Namespace], int], argv: list[str] | None = None) -> int:
    """0 on success, 1 with an ERROR line on a failure, 130 when interrupted."""
    args = parse_args(argv)
    if args.list:
        list_scenes()
        return 0
    try:
        return run(args)
    except Failure as exc:
        print(f"{prog}: ERROR: {exc}", file=sys.stderr, flush=True)
        return 1
    except KeyboardInterrupt:
        print(f"{prog}: interrupted", file=sys.stderr)
        return 130
