"""softpipe's layers only point down: no module imports a layer above its own
(docs/architecture.md). Every import statement of every module is read, including
imports inside functions, so a lazy import cannot hide a back-edge."""

import ast
from pathlib import Path

import pytest

import softpipe

LAYERS = (
    ("base", ("softpipe.constants", "softpipe.validation", "softpipe.transforms",
              "softpipe.mesh", "softpipe.shapes", "softpipe.state", "softpipe.compile_cache",
              "softpipe.errors", "softpipe.fork_safety", "softpipe._version",
              "softpipe.cg")),
    ("textures", ("softpipe.textures",)),
    ("programs", ("softpipe.programs",)),
    ("pipeline", ("softpipe.pipeline",)),
    ("context", ("softpipe.context", "softpipe")),
    ("gl", ("softpipe.gl",)),
    ("lecture", ("softpipe.lecture",)),
    ("teaching", ("softpipe.teaching",)),
    ("cli", ("softpipe.cli", "softpipe.parallel", "softpipe.animation")),
    ("apps", ("softpipe.demo", "softpipe.bench", "softpipe.report", "softpipe.oracle",
              "softpipe.examples",
              "softpipe.__main__")),
)
"""Bottom first. ``softpipe`` (the package's ``__init__``: ``import softpipe as sp``) sits
with the Context it exports; ``softpipe.examples`` is the deprecated alias of the
lecture's replays, kept with the apps that used it."""

PACKAGE = Path(softpipe.__file__).parent


def layer_of(module: str) -> int:
    """The index in LAYERS of the longest prefix naming ``module``."""
    best, rank = "", None
    for index, (_, prefixes) in enumerate(LAYERS):
        for prefix in prefixes:
            if (module == prefix or module.startswith(prefix + ".")) and len(prefix) > len(best):
                best, rank = prefix, index
    if rank is None:
        raise KeyError(f"{module}: in no layer of LAYERS")
    return rank


def module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imported_modules(path: Path) -> list[tuple[int, str]]:
    """(line, absolute module) of every softpipe import in the file, relative ones
    resolved; ``from X import name`` counts as X.name when that is a module."""
    name = module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            found += [(node.lineno, alias.name) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module
            for alias in node.names:
                candidate = f"{target}.{alias.name}"
                is_module = (PACKAGE.parent / Path(*candidate.split("."))).with_suffix(".py")
                is_package = PACKAGE.parent / Path(*candidate.split(".")) / "__init__.py"
                found.append((node.lineno, candidate if is_module.exists() or
                              is_package.exists() else target))
    return [(line, module) for line, module in found
            if module == "softpipe" or module.startswith("softpipe.")]


def back_edges(edges) -> list[str]:
    """The (importer, imported, where) edges that point up a layer."""
    return [f"{where}: {importer} ({LAYERS[layer_of(importer)][0]}) imports {imported} "
            f"({LAYERS[layer_of(imported)][0]})"
            for importer, imported, where in edges if layer_of(imported) > layer_of(importer)]


def package_edges():
    for path in sorted(PACKAGE.rglob("*.py")):
        importer = module_name(path)
        for line, imported in imported_modules(path):
            yield importer, imported, f"{path.relative_to(PACKAGE.parent)}:{line}"


def test_every_module_has_a_layer():
    for path in PACKAGE.rglob("*.py"):
        layer_of(module_name(path))


def test_no_module_imports_a_layer_above_its_own():
    assert back_edges(package_edges()) == []


@pytest.mark.parametrize("importer, imported", [
    ("softpipe.context", "softpipe.teaching.pixel_history"),
    ("softpipe.textures.sampling", "softpipe.programs.cg"),
    ("softpipe.textures.envmaps", "softpipe.context"),
    ("softpipe.programs.baking", "softpipe.context"),
    ("softpipe.teaching.display", "softpipe.report.techniques"),
    ("softpipe.cli", "softpipe.demo"),
    ("softpipe.lecture.mirror", "softpipe.cli"),
    ("softpipe.pipeline.raster", "softpipe.context"),
    ("softpipe.programs.reflection", "softpipe.gl.lecture"),
])
def test_the_checker_flags_an_upward_import(importer, imported):
    """Upward imports of the kinds the layering forbids (the core importing teaching,
    textures importing programs or the Context, a replay importing the command line, a
    shared CLI helper importing a demo ...), each fed to the checker, are refused."""
    edges = back_edges([(importer, imported, "here")])
    assert len(edges) == 1 and importer in edges[0]


def test_softpipe_examples_is_a_deprecated_alias_of_the_lecture_replays():
    """Code written against the old name still runs, warned, on the same modules."""
    import importlib
    import sys

    import softpipe.lecture

    sys.modules.pop("softpipe.examples", None)
    with pytest.warns(DeprecationWarning, match="softpipe.lecture"):
        alias = importlib.import_module("softpipe.examples")
    from softpipe.examples import mirror, shadow

    assert mirror is softpipe.lecture.mirror and shadow is softpipe.lecture.shadow
    assert alias.mirror is mirror
