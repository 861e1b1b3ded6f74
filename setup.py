"""Packaging that pyproject.toml cannot state: the replays stay in ``examples/`` (the
lecture's listings, run as scripts) and install as ``softpipe.examples``, so
``python -m softpipe.demo mirror`` finds them in an installed package.

pyproject.toml's ``packages.find`` cannot add a package mapped from another folder, and
a hand-written package list would drop every subpackage added later; so the list is
found here, as ``packages.find`` did (namespace packages included), plus the mapping.
"""

from setuptools import find_namespace_packages, setup

setup(packages=[*find_namespace_packages(include=["softpipe", "softpipe.*"]), "softpipe.examples"],
      package_dir={"softpipe.examples": "examples"})
