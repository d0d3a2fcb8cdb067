"""Where things are, for tests that start subprocesses or read the checkout: one definition."""

from pathlib import Path

SUPPORT_DIR = Path(__file__).resolve().parent  # the shared test helpers (on sys.path)
TESTS_DIR = SUPPORT_DIR.parent
REPO_ROOT = TESTS_DIR.parent
