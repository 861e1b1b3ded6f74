"""The lecture's OpenGL listings replayed call for call: ``mirror`` (the stencil-buffer
planar mirror, LECTURE.md 3a) and ``shadow`` (the projected planar shadow, section 4).

The folder stays ``examples/`` in the repository and installs as ``softpipe.examples``
(pyproject.toml's ``package-dir``), so ``python -m softpipe.demo mirror`` finds the
replays in an installed package; each file also runs as a script
(``python examples/mirror.py``).
"""
