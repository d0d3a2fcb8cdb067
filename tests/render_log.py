"""A fixture that fails a rendering test on Cycles' "out of SVM stack space" error: a shader
too big for Cycles' stack renders wrong silently, with only that line on the console."""

from __future__ import annotations

import sys

import pytest

SVM_OVERFLOW = "out of SVM stack space"


@pytest.fixture
def svm_checked(capfd: pytest.CaptureFixture[str]):
    """Reads what the test wrote to the process's stdout and stderr (Cycles writes from C),
    passes it on, and fails if Cycles ran out of SVM stack space."""
    yield
    out, err = capfd.readouterr()
    sys.stdout.write(out)
    sys.stderr.write(err)
    assert SVM_OVERFLOW not in out + err, "Cycles ran out of SVM stack space: " + next(
        line for line in (out + err).splitlines() if SVM_OVERFLOW in line)
