"""Fixtures of the GL twin's tests.

Every test here needs an OpenGL context. Where none can be made the tests are skipped,
unless the environment variable CI is set: there a missing context fails them.
"""

from __future__ import annotations

import pytest

from softpipe.gl.shared import SharedContext
from tests.conftest import require_gl


@pytest.fixture(autouse=True, scope="session")
def gl_device() -> SharedContext:
    """The shared GL device; skips the test where there is none (fails it under CI)."""
    return require_gl()
