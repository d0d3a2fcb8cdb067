"""A fixture for rendering tests: fails the test on Cycles' "out of SVM stack space" error
(``exact_render.assert_no_svm_overflow``) once it has run."""

from __future__ import annotations

import exact_render
import pytest


@pytest.fixture
def svm_checked(capfd: pytest.CaptureFixture[str]):
    yield
    exact_render.assert_no_svm_overflow(capfd)
