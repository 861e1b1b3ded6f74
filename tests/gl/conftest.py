"""Fixtures of the GL twin's tests.

Every test here needs an OpenGL context. Where none can be made the tests are skipped,
unless the environment variable CI is set: there a missing context fails them.
"""

from __future__ import annotations

import os

import pytest

from softpipe.gl import GLUnavailableError
from softpipe.gl.shared import SharedContext, shared_context


@pytest.fixture(autouse=True, scope="session")
def gl_device() -> SharedContext:
    """The shared GL device; skips the test where there is none (fails it under CI)."""
    try:
        return shared_context()
    except GLUnavailableError as error:
        if os.environ.get("CI"):
            pytest.fail(f"CI is set, so the GL twin's tests must run: {error}")
        pytest.skip(f"no OpenGL context here: {error}")
