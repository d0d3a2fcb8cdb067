"""``docs/numbers.md``, written by the benchmarks and never by hand.

Each bench command writes its own sections, one per measurement that can run alone, between
``<!-- numbers:KEY begin -->`` and ``<!-- numbers:KEY end -->``: a run replaces only the
sections it measured and keeps every other one (a new key goes at the end). A section holds
its title, the exact command, the date and how long it took, the machine (CPU model, cores),
the bpy version, the git commit, the load average before and after, and what the bench
printed::

    window = numbers_doc.Window()            # before measuring: date, load average
    ...                                      # measure
    window.close()                           # after: load average, duration
    with numbers_doc.captured() as printed:  # still printed to the terminal too
        print_tables(results)
    numbers_doc.write(target, numbers_doc.Section("bench-render", "Render", window,
                                                  bpy="5.0.1", body=printed.getvalue()))

``add_arguments`` gives a bench ``--numbers FILE`` and ``--no-numbers``; ``target`` reads
them. ``dev.sh`` passes the command it was given in ``GL_DEV_COMMAND`` (with the script in
``GL_DEV_SCRIPT``), so a section says ``./dev.sh bench --only render`` where that is what ran.
"""

from __future__ import annotations

import argparse
import contextlib
import fcntl
import io
import os
import platform
import re
import shlex
import subprocess
import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO

ROOT = Path(__file__).resolve().parent.parent
NUMBERS = ROOT / "docs" / "numbers.md"
INTRO = """# Numbers

Written by the benchmarks, never by hand: each bench command replaces its own sections
(between `<!-- numbers:… -->` marker comments) with its output, the machine, the date, the
bpy version, the load average before and after, and the exact command
(`tools/numbers_doc.py`). The machine is shared: compare ratios measured in one run, not
times across runs, and read the load beside each section.
"""


def _begin(key: str) -> str:
    return f"<!-- numbers:{key} begin -->"


def _end(key: str) -> str:
    return f"<!-- numbers:{key} end -->"


# --- where and when -----------------------------------------------------------------------

def _git(*args: str) -> str:
    try:
        return subprocess.run(["git", *args], cwd=ROOT, capture_output=True, text=True,
                              timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return ""


def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def checkout() -> str:
    """The commit measured, and whether files differ from it (numbers.md aside: the benches
    write it themselves)."""
    commit = _git("rev-parse", "--short", "HEAD")
    dirty = bool(_git("status", "--porcelain", "--untracked-files=no", "--", ".",
                      f":!{NUMBERS.relative_to(ROOT)}"))
    return f"{commit}{' (uncommitted changes)' if dirty else ''}" if commit else "?"


def machine() -> dict[str, Any]:
    """The machine, the checkout and the time: what every bench's report starts with."""
    return {"cpu": cpu_model(), "cores": os.cpu_count(),
            "usable_cores": len(os.sched_getaffinity(0)),
            "system": f"{platform.system()} {platform.release()} {platform.machine()}",
            "python": platform.python_version(), "load_average_start": os.getloadavg(),
            "git": checkout(), "date": time.strftime("%Y-%m-%d %H:%M:%S %Z")}


@dataclass
class Window:
    """When one measurement ran, on which commit, and how loaded the machine was before and
    after it."""

    date: str = field(default_factory=lambda: time.strftime("%Y-%m-%d %H:%M %Z"))
    git: str = field(default_factory=checkout)
    load_before: tuple[float, float, float] = field(default_factory=os.getloadavg)
    load_after: tuple[float, float, float] | None = None
    seconds: float | None = None
    _start: float = field(default_factory=time.perf_counter, repr=False)

    def close(self) -> Window:
        self.load_after = os.getloadavg()
        self.seconds = time.perf_counter() - self._start
        return self


def command(argv: list[str] | None = None) -> str:
    """The command that ran this bench: dev.sh's own words when dev.sh started this script,
    else the Python command line."""
    argv = sys.argv if argv is None else argv
    script = Path(argv[0]).resolve()
    given, via = os.environ.get("GL_DEV_COMMAND"), os.environ.get("GL_DEV_SCRIPT")
    if given and via and (ROOT / via).resolve() == script:
        return given
    try:
        shown = str(script.relative_to(ROOT))
    except ValueError:
        shown = str(script)
    return shlex.join(["python", shown, *argv[1:]])


# --- what a section says ------------------------------------------------------------------

@dataclass
class Section:
    key: str  # the marker name: the bench and the measurement, e.g. "bench-render"
    title: str  # its heading in numbers.md (and so its anchor)
    window: Window
    bpy: str | None  # the Blender version measured, None for a bench without Blender
    body: str  # what the bench printed
    markdown: bool = False  # the body is Markdown (tables) rather than plain text
    after: tuple[str, ...] = ()  # the keys it follows: a new section goes after the last of
    #                              them already in the file (else at the end)
    command: str = field(default_factory=command)
    machine: dict[str, Any] = field(default_factory=machine)

    def text(self) -> str:
        w, m = self.window, self.machine

        def load(values: tuple[float, float, float] | None) -> str:
            return " / ".join(f"{x:.2f}" for x in values) if values else "?"

        took = f", {w.seconds:.0f} s" if w.seconds is not None else ""
        lines = [
            _begin(self.key), f"## {self.title}", "",
            f"- command: `{self.command}`",
            f"- run: {w.date}{took}; git {w.git}",
            f"- machine: {m['cpu']}, {m['cores']} cores ({m['usable_cores']} usable), "
            f"{m['system']}",
            f"- bpy {self.bpy}, Python {m['python']}" if self.bpy else
            f"- Python {m['python']} (no Blender)",
            f"- load average (1 / 5 / 15 min): {load(w.load_before)} before, "
            f"{load(w.load_after)} after", ""]
        body = self.body.strip("\n")
        lines += [body] if self.markdown else ["```text", body, "```"]
        lines.append(_end(self.key))
        return "\n".join(lines) + "\n"


def _block(key: str) -> re.Pattern[str]:
    return re.compile(re.escape(_begin(key)) + r".*?" + re.escape(_end(key)) + r"\n?", re.S)


def replace_section(document: str, section: Section) -> str:
    """The document with the section's block replaced; a new one goes after the last of the
    keys it follows that the document has, else at the end."""
    block = section.text()
    if _block(section.key).search(document):
        return _block(section.key).sub(lambda _match: block, document, count=1)
    document = document or INTRO
    for key in reversed(section.after):
        found = _block(key).search(document)
        if found:
            rest = document[found.end():].lstrip("\n")
            return document[:found.end()] + "\n" + block + ("\n" + rest if rest else "")
    return document.rstrip("\n") + "\n\n" + block


def write(path: Path | None, section: Section) -> None:
    """Replace the section in ``path`` (created with the intro if missing); None: nothing.
    A lock keeps two benches that finish at once from losing each other's section."""
    if path is None:
        return
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("a+", encoding="utf-8") as stream:
        fcntl.flock(stream, fcntl.LOCK_EX)
        stream.seek(0)
        updated = replace_section(stream.read(), section)
        stream.seek(0)
        stream.truncate()
        stream.write(updated)
    print(f"numbers: wrote section '{section.title}' of {path}", file=sys.stderr)


# --- what a bench does with it ------------------------------------------------------------

class _Tee(io.TextIOBase):
    def __init__(self, *streams: TextIO) -> None:
        self.streams = streams

    def write(self, text: str) -> int:
        for stream in self.streams:
            stream.write(text)
        return len(text)

    def flush(self) -> None:
        for stream in self.streams:
            stream.flush()


@contextlib.contextmanager
def captured() -> Iterator[io.StringIO]:
    """What is printed inside the block, kept (and still printed)."""
    kept = io.StringIO()
    with contextlib.redirect_stdout(_Tee(sys.stdout, kept)):
        yield kept


def add_arguments(parser: argparse.ArgumentParser) -> None:
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--numbers", type=Path, default=NUMBERS, metavar="FILE",
                       help="write this run's sections into FILE (default: docs/numbers.md)")
    group.add_argument("--no-numbers", action="store_true",
                       help="print only: leave docs/numbers.md as it is")


def target(args: argparse.Namespace) -> Path | None:
    return None if args.no_numbers else args.numbers
