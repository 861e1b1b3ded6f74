"""``python -m softpipe cache``: what it calls stale, and that clear removes only that."""

from __future__ import annotations

import pytest

from softpipe import __main__ as command
from softpipe.compile_cache import SOURCES_HASH, cache_info, stale_entries


@pytest.fixture
def cache(tmp_path, monkeypatch):
    """A cache folder holding one current loop (compiled), one loop of another version
    and the Numba folder of another version."""
    monkeypatch.setenv("SOFTPIPE_CACHE_DIR", str(tmp_path))
    current = tmp_path / "numba" / SOURCES_HASH / "loops"
    current.mkdir(parents=True)
    (current / "softpipe_loop_lit_1.rasterize-22.py311.nbi").write_bytes(b"i" * 10)
    (current / "softpipe_loop_lit_1.rasterize-22.py311.1.nbc").write_bytes(b"c" * 100)
    (tmp_path / "softpipe_loop_lit_1.py").write_text("# current")
    (tmp_path / "softpipe_loop_lit_0.py").write_text("# old version")
    old = tmp_path / "numba" / "0ld0ld0ld0ld"
    old.mkdir()
    (old / "cg.dot-29.py311.1.nbc").write_bytes(b"o" * 1000)
    return tmp_path


def test_stale_is_what_another_version_left(cache):
    assert stale_entries() == [cache / "numba" / "0ld0ld0ld0ld", cache / "softpipe_loop_lit_0.py"]
    info = cache_info()
    assert info["stale_entries"] == 2 and info["stale_bytes"] == 1000 + len("# old version")


def test_clear_stale_keeps_the_current_version(cache, capsys):
    assert command.main(["cache", "clear", "--stale"]) == 0
    assert stale_entries() == []
    assert (cache / "softpipe_loop_lit_1.py").exists()
    assert (cache / "numba" / SOURCES_HASH / "loops").is_dir()
    assert "freed" in capsys.readouterr().out


def test_clear_removes_everything_and_info_reports_it(cache, capsys):
    assert command.main(["cache", "clear"]) == 0
    assert not cache.exists()
    assert command.main(["cache", "info"]) == 0
    assert f"folder: {cache}" in capsys.readouterr().out


def test_stale_is_only_an_option_of_clear(cache, capsys):
    with pytest.raises(SystemExit) as exit_info:
        command.main(["cache", "info", "--stale"])
    assert exit_info.value.code == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 2     # usage, error
