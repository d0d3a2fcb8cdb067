"""Print ``<passed> <failed> <skipped>`` from a pytest JUnit XML report (used by dev.sh).

Errors count as failed. Prints nothing and exits 1 if the report is missing or unreadable.
"""

from __future__ import annotations

import sys
import xml.etree.ElementTree as ET


def counts(path: str) -> tuple[int, int, int]:
    root = ET.parse(path).getroot()
    suites = [root] if root.tag == "testsuite" else root.findall("testsuite")
    tests = failed = skipped = 0
    for suite in suites:
        tests += int(suite.get("tests", 0))
        failed += int(suite.get("failures", 0)) + int(suite.get("errors", 0))
        skipped += int(suite.get("skipped", 0))
    return max(tests - failed - skipped, 0), failed, skipped


def main(argv: list[str]) -> int:
    try:
        passed, failed, skipped = counts(argv[1])
    except (IndexError, OSError, ET.ParseError, ValueError):
        return 1
    print(passed, failed, skipped)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
