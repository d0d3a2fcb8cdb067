"""The README stays a front door, every relative link of the docs leads somewhere (to a file
that exists and, for a ``#section`` link into Markdown, to one of its headings, as GitHub
names their anchors), and docs/numbers.md is what ``tools/numbers_doc.py`` writes: each
bench's run replaces its own section only."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from tools import numbers_doc

ROOT = Path(__file__).resolve().parents[2]
README = ROOT / "README.md"
DOCUMENTS = [README, ROOT / "CONTRIBUTING.md", *sorted((ROOT / "docs").glob("*.md"))]
README_MAX_LINES = 250

_FENCE = re.compile(r"^```.*?^```", re.S | re.M)
_CODE = re.compile(r"`[^`\n]*`")
_LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)\)")
_HEADING = re.compile(r"^#{1,6}\s+(.+?)\s*#*\s*$", re.M)


def _prose(text: str) -> str:
    """The text without code: a link in a code block or span is not a link."""
    return _CODE.sub("", _FENCE.sub("", text))


def links(text: str) -> list[str]:
    return _LINK.findall(_prose(text))


def anchor(heading: str) -> str:
    """GitHub's anchor of a heading: lower case, inline markup and punctuation dropped
    (hyphens and underscores kept), spaces to hyphens."""
    text = re.sub(r"!?\[([^\]]*)\]\([^)]*\)", r"\1", heading)  # a link: its text
    text = re.sub(r"[^\w\- ]", "", text.replace("`", "").lower())
    return text.replace(" ", "-")


def anchors(text: str) -> set[str]:
    seen: dict[str, int] = {}
    out = set()
    for heading in _HEADING.findall(_FENCE.sub("", text)):
        name = anchor(heading)
        count = seen.get(name, 0)
        seen[name] = count + 1
        out.add(name if count == 0 else f"{name}-{count}")  # GitHub numbers repeats
    return out


def broken_links(document: Path) -> list[str]:
    broken = []
    for target in links(document.read_text(encoding="utf-8")):
        if re.match(r"^[a-z][a-z0-9+.-]*:", target):  # https:, mailto: …: not ours to check
            continue
        path, _, section = target.partition("#")
        file = (document.parent / path).resolve() if path else document
        if not file.exists():
            broken.append(f"{target}: no file {file}")
        elif section and file.suffix == ".md" and section not in anchors(
                file.read_text(encoding="utf-8")):
            broken.append(f"{target}: no heading with anchor #{section} in {file.name}")
    return broken


def test_readme_is_at_most_250_lines():
    lines = len(README.read_text(encoding="utf-8").splitlines())
    assert lines <= README_MAX_LINES, f"README.md has {lines} lines (at most {README_MAX_LINES})"


def test_readme_keeps_the_two_commands():
    text = README.read_text(encoding="utf-8")
    for command in ("./dev.sh render", "./dev.sh test"):
        assert command in text


@pytest.mark.parametrize("document", DOCUMENTS, ids=lambda p: str(p.relative_to(ROOT)))
def test_relative_links_lead_somewhere(document):
    assert broken_links(document) == []


def test_the_link_check_finds_a_missing_file_and_a_missing_heading(tmp_path):
    (tmp_path / "other.md").write_text("# Other\n\n## A `code` title, with: punctuation\n")
    page = tmp_path / "page.md"
    page.write_text("# Page\n\n[ok](other.md#a-code-title-with-punctuation) [self](#page) "
                    "![gone](missing.png) [bad](other.md#nowhere) [top](#nothing)\n"
                    "`[not a link](absent.md)`\n\n```\n[nor this](absent.md)\n```\n"
                    "[web](https://example.com/x)\n")
    assert [b.split(":")[0] for b in broken_links(page)] == [
        "missing.png", "other.md#nowhere", "#nothing"]


def test_repeated_headings_get_numbered_anchors():
    assert anchors("## Limits\n\ntext\n\n## Limits\n") == {"limits", "limits-1"}


# --- docs/numbers.md: written by the benches through tools/numbers_doc.py -----------------

def _section(key: str, body: str, **fields) -> numbers_doc.Section:
    window = numbers_doc.Window(date="2025-01-02 03:04 UTC", git="abc1234",
                                load_before=(1.0, 2.0, 3.0))
    window.load_after, window.seconds = (4.0, 5.0, 6.0), 7.0
    machine = {"cpu": "Test CPU @ 1 GHz", "cores": 2, "usable_cores": 2, "system": "Linux",
               "python": "3.11.0"}
    return numbers_doc.Section(key, key.title(), window, body=body, machine=machine,
                               **{"bpy": "5.0.1", "command": "./dev.sh bench"} | fields)


def test_a_section_says_where_when_and_how_it_was_measured():
    text = _section("bench-render", "GL 297 ms", command="./dev.sh bench --only render").text()
    for fact in ("<!-- numbers:bench-render begin -->", "## Bench-Render",
                 "`./dev.sh bench --only render`", "2025-01-02 03:04 UTC", "7 s", "abc1234",
                 "Test CPU @ 1 GHz, 2 cores", "bpy 5.0.1", "1.00 / 2.00 / 3.00 before",
                 "4.00 / 5.00 / 6.00 after", "```text\nGL 297 ms\n```",
                 "<!-- numbers:bench-render end -->"):
        assert fact in text


def test_a_run_replaces_only_its_own_section():
    document = numbers_doc.replace_section("", _section("bench-nodes", "nodes 1"))
    assert document.startswith(numbers_doc.INTRO)
    document = numbers_doc.replace_section(document, _section("bench-render", "render 1"))
    before = document
    document = numbers_doc.replace_section(document, _section("bench-nodes", "nodes 2"))
    assert "nodes 1" not in document and "nodes 2" in document
    assert document.count("numbers:bench-nodes begin") == 1
    assert document.split("<!-- numbers:bench-render begin")[1] == before.split(
        "<!-- numbers:bench-render begin")[1]  # the other section, byte for byte
    assert document.index("nodes 2") < document.index("render 1")  # kept in its place


def test_a_new_section_goes_after_the_sections_it_follows():
    document = numbers_doc.replace_section("", _section("bench-nodes", "nodes"))
    document = numbers_doc.replace_section(document, _section("bench-bake", "bake"))
    document = numbers_doc.replace_section(document, _section(
        "bench-render", "render", after=("bench-nodes", "bench-lights")))
    assert document.index("nodes") < document.index("render") < document.index("bake")
    assert "\n\n\n" not in document and document.endswith("end -->\n")
    document = numbers_doc.replace_section(document, _section(
        "bench-scaling", "scaling", after=("bench-nodes", "bench-bake")))
    assert document.index("bake") < document.index("scaling")
    assert "\n\n\n" not in document and document.endswith("end -->\n")


def test_the_commit_is_the_one_measured():
    window = numbers_doc.Window()
    assert window.git == numbers_doc.checkout() and window.git != "?"


def test_markdown_bodies_are_not_fenced():
    text = _section("normals", "| a | b |\n|---|---|", markdown=True).text()
    assert "```" not in text and "| a | b |" in text


def test_write_keeps_the_rest_of_the_file(tmp_path):
    path = tmp_path / "docs" / "numbers.md"
    numbers_doc.write(path, _section("bench-bake", "bake 1"))
    numbers_doc.write(path, _section("bench-vertex-numpy", "numpy 1"))
    numbers_doc.write(path, _section("bench-bake", "bake 2"))
    text = path.read_text(encoding="utf-8")
    assert "bake 2" in text and "numpy 1" in text and "bake 1" not in text
    numbers_doc.write(None, _section("bench-bake", "bake 3"))  # --no-numbers
    assert path.read_text(encoding="utf-8") == text


def test_the_command_is_dev_sh_s_when_dev_sh_ran_the_script(monkeypatch):
    script = str(ROOT / "tools" / "benchmark.py")
    monkeypatch.setenv("GL_DEV_COMMAND", "./dev.sh bench --only render")
    monkeypatch.setenv("GL_DEV_SCRIPT", "tools/benchmark.py")
    assert numbers_doc.command([script, "--only", "render"]) == "./dev.sh bench --only render"
    other = str(ROOT / "tools" / "normals_table.py")
    assert numbers_doc.command([other, "--no-numbers"]) == (
        "python tools/normals_table.py --no-numbers")


def test_captured_output_is_still_printed(capsys):
    with numbers_doc.captured() as printed:
        print("a table")
    assert printed.getvalue() == "a table\n"
    assert capsys.readouterr().out == "a table\n"


def test_numbers_md_has_each_section_once_and_closed():
    text = (ROOT / "docs" / "numbers.md").read_text(encoding="utf-8")
    begins = re.findall(r"<!-- numbers:(\S+) begin -->", text)
    ends = re.findall(r"<!-- numbers:(\S+) end -->", text)
    assert begins == ends and len(set(begins)) == len(begins)
