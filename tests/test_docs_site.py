"""The documentation site builds in strict mode and its pages render in a browser.

One build (Sphinx, ``-W -n``: a warning or an unresolved reference fails) into a
temporary folder; it runs the lecture notebooks, so a cell that raises fails here. Then
headless Chromium (Debian's ``chromium``) opens the home page, an API page and a notebook
page from a local HTTP server: each page's ``<img>`` elements must have been fetched from
the site (answered 200 with a PNG), the API page must show ``softpipe.as_mesh``'s
signature, and each screenshot must show more than a blank page. Without the ``docs``
extra or Chromium the tests are skipped, unless the environment variable CI is set:
there they fail.
"""

from __future__ import annotations

import functools
import html
import http.server
import importlib
import io
import os
import re
import shutil
import subprocess
import sys
import threading
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
NEEDED = ("sphinx", "myst_nb", "furo", "ipykernel")
CHROMIUM_FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                  "--no-first-run", "--disable-background-networking",
                  "--disable-component-update", "--disable-sync")
PAGES = {"home": "index.html", "api": "api/softpipe.html",
         "notebook": "examples/notebooks/03_planar_reflection.html"}

pytestmark = pytest.mark.slow


def _skip_or_fail(message: str) -> None:
    if os.environ.get("CI"):
        pytest.fail(f"CI is set, so the docs site must build and render: {message}")
    pytest.skip(message)


def _chromium() -> str:
    found = shutil.which("chromium") or shutil.which("chromium-browser")
    if found is None:
        _skip_or_fail("no chromium (apt-get install -y chromium)")
    return found


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    missing = []
    for name in NEEDED:
        try:
            importlib.import_module(name)
        except ImportError:
            missing.append(name)
    if missing:
        _skip_or_fail(f"{', '.join(missing)} not installed (pip install -e '.[docs]')")
    _chromium()                                  # before the build, which takes minutes
    out = tmp_path_factory.mktemp("site")
    build = subprocess.run(
        [sys.executable, "-m", "sphinx", "-W", "-n", "--keep-going", "-q", "-b", "html",
         "docs", str(out)], cwd=ROOT, capture_output=True, text=True)
    assert build.returncode == 0, f"the strict build failed:\n{build.stdout}\n{build.stderr}"
    return out


@pytest.fixture(scope="module")
def served(site):
    """The built site on a localhost port, and the paths it answered 200 for."""
    answered: set[str] = set()

    class Handler(http.server.SimpleHTTPRequestHandler):
        def send_response(self, code, message=None):
            if code == 200:
                answered.add(self.path.split("?")[0])
            super().send_response(code, message)

        def log_message(self, *args):
            pass

    server = http.server.ThreadingHTTPServer(
        ("127.0.0.1", 0), functools.partial(Handler, directory=str(site)))
    threading.Thread(target=server.serve_forever, daemon=True).start()
    yield f"http://127.0.0.1:{server.server_port}/", answered
    server.shutdown()
    server.server_close()


def _browse(tmp_path, url: str, *mode: str) -> subprocess.CompletedProcess:
    profile = tmp_path / f"profile-{len(list(tmp_path.iterdir()))}"
    profile.mkdir()
    return subprocess.run([_chromium(), *CHROMIUM_FLAGS, f"--user-data-dir={profile}",
                           "--window-size=1280,1600", *mode, url],
                          capture_output=True, text=True, timeout=120)


@pytest.mark.parametrize("page", sorted(PAGES))
def test_page_renders_with_its_images(page, site, served, tmp_path):
    from PIL import Image

    base, answered = served
    url = base + PAGES[page]
    answered.clear()
    dom = _browse(tmp_path, url, "--dump-dom").stdout
    assert "</html>" in dom, f"{page}: Chromium returned no page"
    sources = re.findall(r'<img[^>]*\ssrc="([^"]+)"', dom)
    wanted = {"home": 1, "api": 0, "notebook": 4}[page]
    assert len(sources) >= wanted, f"{page}: {len(sources)} images, expected >= {wanted}"
    page_dir = "/" + PAGES[page].rsplit("/", 1)[0] + "/" if "/" in PAGES[page] else "/"
    for source in sources:
        path = os.path.normpath(page_dir + source).replace(os.sep, "/")
        assert path in answered, f"{page}: the browser did not load {source}"
        assert (site / path.lstrip("/")).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", source
    if page == "api":
        signature = re.search(r'id="softpipe\.as_mesh">(.*?)</dt>', dom, re.S)
        assert signature, "the API page does not document softpipe.as_mesh"
        text = html.unescape(re.sub(r"<[^>]+>", "", signature.group(1))).strip()
        assert text.startswith("softpipe.as_mesh(mesh"), text

    shot = tmp_path / f"{page}.png"
    _browse(tmp_path, url, f"--screenshot={shot}")
    image = Image.open(io.BytesIO(shot.read_bytes())).convert("RGB")
    assert image.size == (1280, 1600)
    colours = image.getcolors(maxcolors=1 << 20)
    assert colours is None or len(colours) > 50, f"{page}: the screenshot is nearly blank"
    keep = os.environ.get("SOFTPIPE_DOCS_SCREENSHOTS")
    if keep:
        Path(keep).mkdir(parents=True, exist_ok=True)
        shutil.copy(shot, Path(keep) / shot.name)
