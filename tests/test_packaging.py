"""softpipe as a package: the version written once, ``python -m softpipe``'s routing, and
(slow) the built distributions: the sdist holds what its own tests need and runs them
from the unpacked folder; the wheel, installed in a fresh venv, runs its console scripts.

The slow tests build with ``python -m build`` (the ``dev`` extra), in an isolated
environment that fetches the build requirements from the package index. Where ``build``
is missing they are skipped, unless the environment variable CI is set: there they fail.
"""

from __future__ import annotations

import inspect
import io
import os
import re
import shutil
import site
import subprocess
import sys
import tarfile
import zipfile
from pathlib import Path

import pytest

import softpipe
from softpipe import __main__ as command

try:
    import tomllib
except ImportError:                     # Python 3.10: pytest's own dependency
    import tomli as tomllib

ROOT = Path(__file__).parents[1]
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())
SHIPPED_TREES = ("tests", "examples", "docs")
"""The folders of the repository whose every tracked file the sdist holds."""


def test_the_version_is_written_once_and_read_by_the_build():
    assert "version" not in PYPROJECT["project"] and PYPROJECT["project"]["dynamic"] == ["version"]
    assert PYPROJECT["tool"]["setuptools"]["dynamic"]["version"] == {
        "attr": "softpipe._version.__version__"}
    from softpipe._version import __version__
    assert softpipe.__version__ is __version__
    assert re.fullmatch(r"\d+\.\d+\.\d+", __version__)


def test_the_changelog_names_this_version_as_the_newest_release():
    releases = re.findall(r"^## \[(\d[^\]]*)\]", (ROOT / "CHANGELOG.md").read_text(), re.M)
    assert releases[0] == softpipe.__version__
    assert "## [Unreleased]" in (ROOT / "CHANGELOG.md").read_text()


def test_the_console_scripts_are_the_commands_of_python_m_softpipe():
    assert PYPROJECT["project"]["scripts"] == {
        "softpipe": "softpipe.__main__:main",
        **{f"softpipe-{name}": f"{module}:main"
           for name, (module, _) in command.FORWARDED.items()}}


@pytest.mark.parametrize("name", sorted(command.FORWARDED))
def test_each_forwarded_module_has_a_main_that_takes_argv(name):
    import importlib
    main = importlib.import_module(command.FORWARDED[name][0]).main
    assert list(inspect.signature(main).parameters) == ["argv"]


def test_without_a_command_it_prints_the_overview_and_every_command(capsys):
    assert command.main([]) == 0
    overview = capsys.readouterr().out
    for name in (*command.FORWARDED, "cache"):
        assert re.search(rf"^\s+{name}\s+\S", overview, re.M), name
    assert "--version" in overview


def test_version_prints_the_package_and_its_version(capsys):
    with pytest.raises(SystemExit) as exit_info:
        command.main(["--version"])
    assert exit_info.value.code == 0
    assert capsys.readouterr().out == f"softpipe {softpipe.__version__}\n"


@pytest.mark.parametrize("name", sorted(command.FORWARDED))
@pytest.mark.parametrize("argv", [[], ["--help"], ["mirror", "--size", "64x64", "-h"],
                                  ["--version", "--", "x"]])
def test_a_command_hands_every_word_after_it_to_its_module(name, argv, monkeypatch):
    import importlib
    module = importlib.import_module(command.FORWARDED[name][0])
    received = []
    monkeypatch.setattr(module, "main", lambda argv: received.append(argv) or 7)
    assert command.main([name, *argv]) == 7
    assert received == [argv]


def test_demo_list_through_python_m_softpipe_is_the_demo_module_s(capsys):
    from softpipe import demo
    assert demo.main(["list"]) == 0
    direct = capsys.readouterr().out
    assert command.main(["demo", "list"]) == 0
    assert capsys.readouterr().out == direct and "mirror" in direct


def test_an_unknown_command_exits_2_in_one_line(capsys):
    with pytest.raises(SystemExit) as exit_info:
        command.main(["render"])
    assert exit_info.value.code == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 2     # usage, error


# -- the built distributions (slow) -----------------------------------------------------
def run(args, **kwargs) -> subprocess.CompletedProcess:
    """Run ``args``; a failure shows its output."""
    result = subprocess.run([str(arg) for arg in args], capture_output=True, text=True,
                            **kwargs)
    assert result.returncode == 0, f"{args}: exit {result.returncode}\n{result.stdout}" \
                                   f"\n{result.stderr}"
    return result


@pytest.fixture(scope="module")
def dist(tmp_path_factory) -> dict[str, Path]:
    """{"sdist": ..., "wheel": ...}: ``python -m build``, which builds the sdist and then
    the wheel from the unpacked sdist."""
    try:
        import build  # noqa: F401
    except ImportError:
        if os.environ.get("CI"):
            pytest.fail("CI is set, so the distributions must be built: pip install build")
        pytest.skip("build not installed (pip install -e '.[dev]')")
    out = tmp_path_factory.mktemp("dist")
    run([sys.executable, "-m", "build", "--outdir", out, ROOT])
    (sdist,), (wheel,) = out.glob("*.tar.gz"), out.glob("*.whl")
    return {"sdist": sdist, "wheel": wheel}


def tracked_files(folders) -> list[str]:
    """The files git tracks under ``folders`` of this checkout; skips where this is no git
    checkout (an unpacked sdist) or git is missing."""
    if shutil.which("git") is None or not (ROOT / ".git").exists():
        pytest.skip("no git checkout here: no list of tracked files to compare with")
    return run(["git", "-C", ROOT, "ls-files", "--", *folders]).stdout.split()


@pytest.mark.slow
def test_the_sdist_holds_every_tracked_test_example_and_doc(dist):
    with tarfile.open(dist["sdist"]) as archive:
        names = {name.partition("/")[2] for name in archive.getnames()}
    expected = tracked_files(SHIPPED_TREES)
    assert len(expected) > 100
    assert sorted(set(expected) - names) == []
    assert {"README.md", "LICENSE", "CHANGELOG.md", "pyproject.toml"} <= names


@pytest.mark.slow
def test_the_unpacked_sdist_runs_its_own_tests(dist, tmp_path):
    with tarfile.open(dist["sdist"]) as archive:
        safe = {"filter": "data"} if hasattr(tarfile, "data_filter") else {}  # 3.10.12+
        archive.extractall(tmp_path, **safe)
    (unpacked,) = tmp_path.iterdir()
    env = {**os.environ, "PYTHONPATH": str(unpacked)}
    where = run([sys.executable, "-c", "import softpipe; print(softpipe.__file__)"],
                cwd=unpacked, env=env).stdout
    assert Path(where.strip()).is_relative_to(unpacked)
    result = run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                  "-m", "not slow", "tests/test_layers.py", "tests/test_docs.py",
                  "tests/test_notebooks.py", "tests/test_packaging.py"],
                 cwd=unpacked, env=env)
    assert re.search(r"\d+ passed", result.stdout)


@pytest.mark.slow
def test_the_wheel_holds_the_license_py_typed_and_this_version(dist):
    with zipfile.ZipFile(dist["wheel"]) as wheel:
        info = f"softpipe-{softpipe.__version__}.dist-info"      # the wheel's metadata folder
        assert "softpipe/py.typed" in wheel.namelist()
        assert wheel.read(f"{info}/licenses/LICENSE") == (ROOT / "LICENSE").read_bytes()
        metadata = wheel.read(f"{info}/METADATA").decode()
    assert f"\nVersion: {softpipe.__version__}\n" in metadata
    assert "\nLicense-Expression: MIT\n" in metadata


@pytest.mark.slow
def test_the_wheel_installed_in_a_fresh_venv_runs_its_console_scripts(dist, tmp_path):
    """The wheel installed without its dependencies into a new venv that sees this
    interpreter's site-packages through a .pth file (written after the install, so pip
    never touches them), then its commands run in an empty folder."""
    env = {name: value for name, value in os.environ.items() if name != "PYTHONPATH"}
    venv = tmp_path / "venv"
    run([sys.executable, "-m", "venv", venv], env=env)
    python = venv / "bin" / "python"
    run([python, "-m", "pip", "install", "-q", "--no-deps", "--no-index", dist["wheel"]],
        env=env)
    purelib = run([python, "-c", "import sysconfig; print(sysconfig.get_path('purelib'))"],
                  env=env)
    Path(purelib.stdout.strip(), "dependencies.pth").write_text(
        "\n".join(site.getsitepackages()) + "\n")
    empty = tmp_path / "empty"
    empty.mkdir()
    where = run([python, "-c", "import softpipe; print(softpipe.__file__)"], cwd=empty, env=env)
    assert Path(where.stdout.strip()).is_relative_to(venv)

    run([venv / "bin" / "softpipe-demo", "mirror", "--size", "64x64", "--out", "X.png"],
        cwd=empty, env=env)
    from PIL import Image
    with Image.open(io.BytesIO((empty / "X.png").read_bytes())) as image:
        assert image.size == (64, 64)
    version = run([venv / "bin" / "softpipe", "--version"], cwd=empty, env=env)
    assert version.stdout == f"softpipe {softpipe.__version__}\n"
