"""The course site in Chromium, opened from ``file://`` with every request outside the site's folder blocked
(and counted): the index and each page (a planar arm, the Panda, the whole-arm spheres) load without a page
error and without asking for anything outside the folder, every image loads, every link resolves to a file
of the site, and each page's replay moves: two screenshots of its 3-D scene, taken apart, differ."""

from pathlib import Path
from urllib.parse import unquote, urlparse

import numpy as np
import pytest

from vbic_demo.record.site import build_site

import polling
from browser_util import FRAME_CAP_JS, FRAME_HZ, PAGE_TIMEOUT_MS, SCENE_CANVAS, pixels

pytestmark = pytest.mark.browser

PRESETS = ("fig4", "panda_z", "whole-arm")  # a planar arm, the Panda's meshes, the link spheres
VIEWPORT = {"width": 1100, "height": 1400}

LINKS_JS = """() => [...document.querySelectorAll('a[href]')].map(a => a.href)"""
IMAGES_JS = """() => [...document.images].map(i => ({src: i.src, ok: i.complete && i.naturalWidth > 0}))"""


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    out = tmp_path_factory.mktemp("site")
    build_site(out, PRESETS, say=lambda line: None)
    return out


class Offline:
    """A page of ``folder`` from file://; requests outside the folder are aborted and kept in ``outside``."""

    def __init__(self, chromium, folder: Path) -> None:
        self.context = chromium.browser().new_context(viewport=VIEWPORT)
        self.prefix = folder.resolve().as_uri() + "/"
        self.outside: list[str] = []
        self.errors: list[str] = []
        self.context.route("**/*", self._route)
        self.page = self.context.new_page()
        self.page.add_init_script(FRAME_CAP_JS % FRAME_HZ)
        self.page.set_default_timeout(PAGE_TIMEOUT_MS)
        self.page.on("pageerror", lambda err: self.errors.append(str(err)))

    def _route(self, route) -> None:
        url = route.request.url
        if url.startswith(self.prefix) or url.startswith("data:") or url.startswith("blob:"):
            route.continue_()
        else:
            self.outside.append(url)
            route.abort()

    def open(self, name: str):
        self.page.goto(self.prefix + name, wait_until="load")
        return self.page

    def close(self) -> None:
        self.context.close()


@pytest.fixture
def offline(chromium, site):
    browser = Offline(chromium, site)
    yield browser
    browser.close()


def _file_of(url: str, site: Path) -> Path:
    parsed = urlparse(url)
    assert parsed.scheme == "file", f"{url} is not a file of the site"
    return Path(unquote(parsed.path))


def _check_links_and_images(page, site: Path) -> list[str]:
    links = page.evaluate(LINKS_JS)
    for url in links:
        path = _file_of(url, site)
        assert path.parent == site.resolve() and path.is_file(), f"{url} does not resolve to a file of the site"
    images = page.evaluate(IMAGES_JS)
    assert images and all(i["ok"] for i in images), f"images not loaded: {[i['src'] for i in images if not i['ok']]}"
    return links


def test_the_index_lists_every_page_and_its_links_resolve(offline, site):
    page = offline.open("index.html")
    links = _check_links_and_images(page, site)
    assert {_file_of(u, site).name for u in links} == {f"{name}.html" for name in PRESETS}
    assert offline.outside == [] and offline.errors == []


@pytest.mark.parametrize("name", PRESETS)
def test_a_page_loads_offline_and_its_replay_moves(offline, site, name, tmp_path):
    page = offline.open(f"{name}.html")
    links = _check_links_and_images(page, site)
    assert {"index.html", f"{name}-replay.html", f"{name}.csv"} <= {_file_of(u, site).name for u in links}
    frame = page.frame_locator("iframe.replay")
    canvas = frame.locator(SCENE_CANVAS).last
    canvas.wait_for(state="visible")
    page.locator("iframe.replay").scroll_into_view_if_needed()

    def drawn() -> list[np.ndarray]:  # the scene once it shows colour, not only the grey floor (viser fades it in)
        shot = pixels(canvas.screenshot())
        return [shot] if float(np.mean(shot.max(axis=2) - shot.min(axis=2) > 60)) > 0.002 else []

    (first,) = polling.wait_until(drawn, PAGE_TIMEOUT_MS / 1000, f"{name}: the replay's scene drawn")
    (tmp_path / "first.png").write_bytes(canvas.screenshot())

    def moved() -> float | None:
        changed = float(np.mean(np.abs(pixels(canvas.screenshot()) - first).max(axis=2) > 40))
        return changed if changed > 0.001 else None

    polling.wait_until(moved, PAGE_TIMEOUT_MS / 1000, f"{name}: the replay moving")
    assert offline.outside == [], f"requests outside the site: {offline.outside[:3]}"
    assert offline.errors == [], f"page errors: {offline.errors}"
