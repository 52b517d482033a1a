"""The generated pages in a real browser (headless Chromium through Playwright).

Each page must load every image (``naturalWidth > 0``), log no console error, page error
or failed request, and have every local link resolve (the file exists; an anchor exists
in its page); a screenshot of each is saved in the run's folder (``<out>/screenshots/``).

The browser is Debian's ``chromium`` (``.ci/run`` installs it with apt-get when it is
missing); Playwright drives it through ``executable_path``, so nothing is downloaded. The
tests are skipped, with the reason printed, only where no browser can be had.
"""

from __future__ import annotations

import re
import shutil
import sys
from pathlib import Path
from urllib.parse import unquote, urljoin, urlparse

import pytest
from test_runner import FakeSolvers

from comparison.cli import main
from comparison.runner import run_scene
from comparison.scenes import resolve_scene

#: the flags the browser runs with (as root: no sandbox; no network, no first-run chores)
FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
_IMAGES = "() => [...document.images].map(i => [i.getAttribute('src').slice(0, 80), \
i.complete && i.naturalWidth > 0])"
_LINKS = "() => [...document.querySelectorAll('a[href]')].map(a => a.getAttribute('href'))"
_IDS = "() => [...document.querySelectorAll('[id], a[name]')].map(e => e.id || e.name)"


def _chromium() -> str | None:
    for exe in (shutil.which("chromium"), "/usr/bin/chromium", shutil.which("chromium-browser")):
        if exe and Path(exe).is_file():
            return exe
    return None


@pytest.fixture(scope="module")
def browser(tmp_path_factory, pytestconfig):
    reason = None
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        reason = "playwright is not installed (pip install -e '.[test]')"
    exe = _chromium()
    if reason is None and exe is None:
        reason = "no chromium on this machine (as root: apt-get install -y chromium)"
    if reason is not None:
        # the reason on the terminal, not only in the -rs summary
        capture = pytestconfig.pluginmanager.getplugin("capturemanager")
        with capture.global_and_fixture_disabled():
            print(f"\ntest_browser skipped: {reason}", file=sys.stderr)
        pytest.skip(reason)
    with sync_playwright() as pw:
        ctx = pw.chromium.launch_persistent_context(
            str(tmp_path_factory.mktemp("chromium-profile")),  # a fresh --user-data-dir
            executable_path=exe,
            headless=True,
            args=FLAGS,
            viewport={"width": 1280, "height": 900},
        )
        try:
            yield ctx
        finally:
            ctx.close()


def _anchors_in(path: Path) -> set[str]:
    text = path.read_text(encoding="utf-8", errors="replace")
    return set(re.findall(r"""\b(?:id|name)\s*=\s*["']([^"']+)["']""", text))


def check_page(ctx, page_path: Path, shot: Path) -> dict:
    """Open ``page_path``; the problems found (lists of strings) and the counts checked."""
    page = ctx.new_page()
    problems: list[str] = []
    page.on(
        "console",
        lambda m: problems.append(f"console error: {m.text}") if m.type == "error" else None,
    )
    page.on("pageerror", lambda e: problems.append(f"page error: {e}"))
    page.on("requestfailed", lambda r: problems.append(f"request failed: {r.url} ({r.failure})"))
    try:
        page.goto(page_path.resolve().as_uri(), wait_until="load")
        images = page.evaluate(_IMAGES)
        problems += [f"image not loaded: {src}" for src, ok in images if not ok]
        ids = set(page.evaluate(_IDS))
        hrefs = page.evaluate(_LINKS)
        for href in hrefs:
            problems += _link_problems(page.url, href, ids)
        shot.parent.mkdir(parents=True, exist_ok=True)
        page.screenshot(path=str(shot), full_page=True)
    finally:
        page.close()
    return {"problems": problems, "images": len(images), "links": len(hrefs)}


def _link_problems(base: str, href: str, ids: set[str]) -> list[str]:
    if href.startswith("#"):
        return [] if href[1:] in ids else [f"anchor missing: {href}"]
    url = urlparse(urljoin(base, href))
    if url.scheme != "file":
        return []  # not followed: the tests run offline (the pages have none today)
    target = Path(unquote(url.path))
    if not target.is_file():
        return [f"link to a missing file: {href}"]
    if url.fragment and url.fragment not in _anchors_in(target):
        return [f"anchor missing in {target.name}: #{url.fragment}"]
    return []


def _check_all(ctx, pages: list[Path], shots: Path, capsys) -> None:
    found = {}
    for p in pages:
        shot = shots / f"{p.parent.name}-{p.stem}.png"
        res = check_page(ctx, p, shot)
        assert shot.stat().st_size > 5000, shot
        found[str(p)] = res
        with capsys.disabled():
            print(
                f"\n  {p}: {res['images']} images, {res['links']} links; screenshot {shot}",
                file=sys.stderr,
            )
    bad = {p: r["problems"] for p, r in found.items() if r["problems"]}
    assert not bad, bad


def test_fake_scene_report_and_small_dossier(browser, tmp_path, capsys):
    """A scene report (fake solvers: fast) and the dossier of two cheap real cases."""
    scene_out = tmp_path / "quick"
    run_scene(resolve_scene("quick"), scene_out, quiet=True, backends=FakeSolvers().backends())
    out = tmp_path / "dossier"
    args = ["verify", "--out", str(out), "--serial", "--quiet", "--cases"]
    assert main([*args, "gci-celik"]) == 0
    pages = [scene_out / "report.html", out / "index.html", *sorted((out / "cases").glob("*.html"))]
    _check_all(browser, pages, tmp_path / "screenshots", capsys)


def test_checker_finds_broken_images_links_and_errors(browser, tmp_path):
    """The checks can fail: a page with each defect."""
    (tmp_path / "ok.html").write_text("<p id='here'>x</p>")
    bad = tmp_path / "bad.html"
    bad.write_text(
        "<html><body><img src='nothing.png'><a href='gone.html'>a</a><a href='#nowhere'>b</a>"
        "<a href='ok.html#there'>c</a><a href='ok.html#here'>d</a>"
        "<script>console.error('boom')</script></body></html>"
    )
    probs = check_page(browser, bad, tmp_path / "shot.png")["problems"]
    text = "\n".join(probs)
    assert "image not loaded: nothing.png" in text
    assert "link to a missing file: gone.html" in text
    assert "anchor missing: #nowhere" in text and "anchor missing in ok.html: #there" in text
    assert "console error: boom" in text and "#here" not in text


@pytest.mark.slow
def test_real_quick_scene_in_the_dossier(browser, tmp_path, capsys):
    """The real quick scene through crosscheck verify: the index, every case page, and the
    scene's own report."""
    out = tmp_path / "dossier"
    code = main(
        [
            "verify",
            "--out",
            str(out),
            "--serial",
            "--quiet",
            "--cases",
            "scene-quick,fe-carslaw-jaeger",
        ]
    )
    assert code == 0
    pages = [
        out / "index.html",
        *sorted((out / "cases").glob("*.html")),
        *sorted((out / "scenes").glob("*/report.html")),
    ]
    assert any(p.name == "report.html" for p in pages)
    _check_all(browser, pages, out / "screenshots", capsys)
