"""``report.html`` in a real browser: headless Chromium (Debian's ``chromium``) via Playwright.

Checks what a person opening the page would see: no console errors, every plot drawn (its
canvas has ink), the animation loaded and playing, and the time cursor moving with it. A
screenshot is kept as a test artefact in ``$CRASHLAB_TEST_ARTIFACTS`` (default
``test-artifacts/`` at the repository root). Skipped, with the reason, where Playwright or
Chromium is missing (``.ci/run`` installs Chromium when it runs as root).
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import numpy as np
import pytest

from crashlab.export import animation as anim
from crashlab.export.page import PAGE_FILE, write_run_page

SHORT = "collision.duration=0.3 s"  # as test_neck_loads: the cached run is shared
ROOT = Path(__file__).resolve().parents[2]
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


def _artefacts() -> Path:
    folder = Path(os.environ.get("CRASHLAB_TEST_ARTIFACTS", ROOT / "test-artifacts"))
    folder.mkdir(parents=True, exist_ok=True)
    return folder


@pytest.fixture(scope="module")
def page_file(crash, tmp_path_factory) -> Path:
    result = crash("rear_33kmh", SHORT).result
    folder = tmp_path_factory.mktemp("page")
    movie = anim.write_run_animation(result, folder)
    return write_run_page(result, folder, movie)


def test_page_is_self_contained(page_file: Path):
    html = page_file.read_text(encoding="utf-8")
    assert page_file.name == PAGE_FILE
    # nothing is fetched: no external script, style, image or video
    for needle in ('src="http', "src='http", 'href="http', "@import", "url(http"):
        assert needle not in html
    assert "data:video/mp4;base64," in html or "data:image/gif;base64," in html
    assert "uPlot" in html  # the library is inlined
    assert "m/s^2" not in html.split("<script")[0]  # units as symbols in the text before JS


def test_page_in_chromium(page_file: Path):
    playwright = pytest.importorskip("playwright.sync_api", reason="Playwright not installed")
    if CHROMIUM is None:
        pytest.skip("no chromium on PATH (apt-get install chromium; .ci/run does it as root)")
    errors: list[str] = []
    with playwright.sync_playwright() as p:
        browser = p.chromium.launch(
            executable_path=CHROMIUM,
            args=["--no-sandbox", "--autoplay-policy=no-user-gesture-required"],
        )
        try:
            page = browser.new_page(viewport={"width": 1400, "height": 1100})
            page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
            page.on("pageerror", lambda e: errors.append(str(e)))
            page.goto(page_file.as_uri())
            page.wait_for_function("window.crashlabPlots && window.crashlabPlots.length > 0")
            # every plot's canvas has ink: more than 1 % non-white pixels
            inked = page.evaluate(
                """() => window.crashlabPlots.map(u => {
                    const c = u.ctx.canvas, d = u.ctx.getImageData(0, 0, c.width, c.height).data;
                    let ink = 0;
                    for (let k = 0; k < d.length; k += 4)
                        if (d[k + 3] > 0 && (d[k] < 240 || d[k + 1] < 240 || d[k + 2] < 240)) ink++;
                    return ink / (c.width * c.height);
                })"""
            )
            assert len(inked) == 6 and min(inked) > 0.01, inked
            page.wait_for_function(
                "document.getElementById('animation').readyState >= 2", timeout=20_000
            )
            video = page.evaluate(
                "(() => { const v = document.getElementById('animation');"
                " return [v.duration, v.videoWidth, v.videoHeight]; })()"
            )
            frames = round(0.3 / anim.DEFAULT_FRAME_STEP) + 1
            assert video[0] == pytest.approx(frames / anim.FPS, abs=0.1)
            assert video[1:] == list(anim.SIZE)
            # the video shows a picture: sample its current frame on a canvas
            painted = page.evaluate(
                """() => { const v = document.getElementById('animation');
                    const c = document.createElement('canvas'); c.width = 320; c.height = 180;
                    const x = c.getContext('2d'); x.drawImage(v, 0, 0, 320, 180);
                    const d = x.getImageData(0, 0, 320, 180).data; let ink = 0;
                    for (let k = 0; k < d.length; k += 4) if (d[k] < 200) ink++;
                    return ink / (320 * 180); }"""
            )
            assert painted > 0.02
            # play: the cursor follows the video's time, in simulated milliseconds
            page.evaluate("document.getElementById('animation').play()")
            page.wait_for_function("window.crashlabCursor.time > 20", timeout=20_000)
            first = page.evaluate("window.crashlabCursor.time")
            page.wait_for_timeout(800)
            second = page.evaluate("window.crashlabCursor.time")
            state = page.evaluate(
                "(() => { const v = document.getElementById('animation');"
                " return [v.currentTime, window.crashlabCursor.time]; })()"
            )
            assert second > first
            scale = anim.DEFAULT_FRAME_STEP * anim.FPS  # simulated s per video s
            assert state[1] == pytest.approx(state[0] * scale * 1e3, abs=20.0)
            page.evaluate("document.getElementById('animation').pause()")
            # the red cursor line is drawn on the plots: the pixel column at the cursor time
            column = page.evaluate(
                """() => { const u = window.crashlabPlots[0];
                    const x = Math.round(u.valToPos(window.crashlabCursor.time, 'x', true));
                    const d = u.ctx.getImageData(x, u.bbox.top, 1, u.bbox.height).data;
                    let red = 0;
                    for (let k = 0; k < d.length; k += 4)
                        if (d[k] > 180 && d[k + 1] < 90 && d[k + 2] < 90) red++;
                    return red / u.bbox.height; }"""
            )
            assert column > 0.5
            page.screenshot(path=str(_artefacts() / "report_page.png"), full_page=True)
        finally:
            browser.close()
    assert errors == []
    shot = _artefacts() / "report_page.png"
    assert shot.stat().st_size > 10_000
    from PIL import Image

    assert np.ptp(np.asarray(Image.open(shot).convert("L"))) > 100
