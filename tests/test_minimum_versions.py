"""The declared lower bounds are the versions CI's minimum-versions job tests.

``.ci/run`` installs ``tests/minimum-versions.txt`` (as pip constraints) with the
``dev``, ``gl`` and ``mp4`` extras on the oldest supported Python and runs the quick tests, so a
lower bound in pyproject.toml is true only while the file pins exactly that version.
"""

from __future__ import annotations

import re
from pathlib import Path

from packaging.requirements import Requirement
from packaging.utils import canonicalize_name
from packaging.version import Version

try:
    import tomllib
except ModuleNotFoundError:                 # Python 3.10: pytest brings tomli
    import tomli as tomllib

ROOT = Path(__file__).resolve().parent.parent
PINS = Path(__file__).with_name("minimum-versions.txt")
TESTED_EXTRAS = ("dev", "gl", "mp4")
"""The extras .ci/run installs with the minimum versions."""

PIN = re.compile(r"(?P<name>[A-Za-z0-9._-]+)==(?P<version>[^\s#]+)\s+#\s*\S")
"""A pin line: ``name==version  # why this is the oldest``."""


def declared_requirements() -> list[Requirement]:
    """The dependencies and the tested extras' requirements of pyproject.toml."""
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    extras = project["optional-dependencies"]
    return [Requirement(line)
            for line in project["dependencies"] + [r for e in TESTED_EXTRAS for r in extras[e]]]


def lower_bounds(requirement: Requirement) -> list[str]:
    """The versions of the requirement's '>=' specifiers."""
    return [s.version for s in requirement.specifier if s.operator == ">="]


def pinned_versions() -> dict[str, Version]:
    """Each pinned name (canonical) -> its version; fails on a line that is not a pin with
    its reason, a comment or blank."""
    pins = {}
    for number, line in enumerate(PINS.read_text().splitlines(), 1):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        match = PIN.match(line.strip())
        assert match, f"{PINS.name}:{number}: not 'name==version  # why': {line!r}"
        pins[canonicalize_name(match["name"])] = Version(match["version"])
    return pins


def test_every_tested_requirement_has_one_lower_bound():
    for requirement in declared_requirements():
        assert len(lower_bounds(requirement)) == 1, f"{requirement}: expected one '>='"


def test_the_pins_are_the_declared_lower_bounds():
    declared = {canonicalize_name(r.name): Version(lower_bounds(r)[0])
                for r in declared_requirements()}
    assert pinned_versions() == declared


def test_the_pin_pattern_refuses_a_pin_without_its_reason():
    assert PIN.match("numba==0.60.0  # 0.59.1: math.log2")
    assert not PIN.match("numba==0.60.0")
    assert not PIN.match("numba>=0.60.0  # a bound, not a pin")
