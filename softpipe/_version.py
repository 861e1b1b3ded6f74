"""softpipe's version, written once: pyproject.toml reads it (setuptools' dynamic version)
and ``softpipe.__version__`` is this."""

__version__ = "0.1.0"
