"""Sphinx configuration of softpipe's documentation site (docs/site.md says how it is
built): the Markdown guides through MyST, the notebooks through myst-nb (executed during
the build, a failing cell fails it), the API reference through autodoc.

    python -m sphinx -W -n --keep-going -b html docs docs/_build/html
"""

from __future__ import annotations

from sphinx.ext.napoleon import _process_docstring

import softpipe  # the installed one (pip install -e ".[docs]"), which the notebooks run too

project = "softpipe"
author = "softpipe developers"
copyright = "2026, softpipe developers"
release = version = softpipe.__version__

extensions = ["myst_nb", "sphinx.ext.autodoc", "sphinx.ext.napoleon", "sphinx.ext.mathjax"]
root_doc = "index"
exclude_patterns = ["_build", "**/.ipynb_checkpoints"]
html_theme = "furo"
html_title = f"softpipe {release}"

# Strict: the build runs with -W -n, so every reference must resolve. Names from other
# projects cannot (no intersphinx: the build needs no network) and are ignored here, by
# their package's prefix only.
nitpicky = True
nitpick_ignore_regex = [
    (r"py:class", r"softpipe\.report\.measure\.Result"),   # a TypeVar: nothing to link to
    (r"py:.*", r"(numpy|np|numba|trimesh|moderngl|imageio|PIL|IPython)(\..*)?"),
    (r"py:.*", r"(NDArray|ArrayLike|DTypeLike)"),
    (r"py:class", r"(argparse|collections\.abc|os|pathlib|typing|types|enum)\..*|Path"),  # stdlib
    # numpydoc's attribute types are prose: shapes "(N, 3)", ranges "0..255", dtypes named
    # bare ("float32"), "4 floats"; napoleon hands them to Sphinx as class names. No class
    # name has a space, and softpipe's classes are CamelCase: a bare lowercase word is prose.
    (r"py:class", r"[\d.]+|[A-Z]|[a-z_-]+|(float|u?int)(8|16|32|64)|.*\s.*|.*[;.]"),
    # Sphinx 9 splits an annotation holding an ellipsis (tuple[X, ...]) at its commas and
    # looks the pieces up as classes ("dict[str"): a piece with an open bracket is no name
    (r"py:class", r"[^\]]*\[[^\]]*"),
]

# Guides in Markdown, with GitHub-style heading anchors so that [x](page.md#a-heading) works.
myst_heading_anchors = 3
myst_enable_extensions = ["dollarmath"]

# The notebooks are committed without outputs: each runs during every build, in its own
# folder, and a cell that raises fails the build.
nb_execution_mode = "force"
nb_execution_raise_on_error = True
nb_execution_timeout = 600
nb_execution_show_tb = True

autodoc_member_order = "bysource"
autodoc_typehints = "signature"
# numpydoc's "Parameters" sections give shapes and dtypes in prose ("(N, 3) float"):
# rendered as written, not as references to classes named "N" or "float".
napoleon_google_docstring = False
napoleon_use_param = False
napoleon_use_rtype = False
napoleon_use_ivar = True
autodoc_default_options = {"members": True, "show-inheritance": True}


def _numpydoc_sections(app, what, name, obj, options, lines) -> None:
    """napoleon for docstrings with sections only: it reads the first line of an
    attribute's or property's docstring as "type: description", and softpipe's are prose
    ("What draws: softpipe's pipeline or the GL one")."""
    if what not in ("attribute", "property", "data"):
        _process_docstring(app, what, name, obj, options, lines)


def setup(app) -> None:
    for listener in list(app.events.listeners["autodoc-process-docstring"]):
        if listener.handler is _process_docstring:
            app.disconnect(listener.id)
    app.connect("autodoc-process-docstring", _numpydoc_sections)
