"""The live view in a real browser (issue 14): Debian's headless Chromium driven by Playwright.

Playwright's own browser download is never used: it drives ``/usr/bin/chromium`` (``.ci/run``
installs the Debian packages ``chromium`` and ``chromium-driver``). The page loads, the robots
move on the canvas between two screenshots, an order submitted from the form succeeds and its
row turns "succeeded", and a bad station shows the planner's one-line error.
"""

from __future__ import annotations

import io
import os
import shutil
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from auranav.view.live_view import LiveView
from auranav.viz.video import ROBOT_COLOURS

CHROMIUM = Path("/usr/bin/chromium")
CHROMIUM_FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
SCREENSHOT = os.environ.get("AURANAV_VIEW_SCREENSHOT")
"""Also save the page's screenshot there (the README's docs/live-view.png is made so)."""

pytestmark = [pytest.mark.slow, pytest.mark.timeout(900)]


@pytest.fixture
def page() -> Iterator[object]:
    if not CHROMIUM.exists():
        message = f"{CHROMIUM} is missing: apt-get install chromium chromium-driver (.ci/run does)"
        if os.environ.get("CI"):
            pytest.fail(message)
        pytest.skip(message)
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(
            executable_path=str(CHROMIUM),
            args=CHROMIUM_FLAGS,  # Playwright gives it a new empty profile folder
        )
        try:
            # the page's Content-Security-Policy forbids eval; the test's own checks need it
            page = browser.new_page(viewport={"width": 1500, "height": 950}, bypass_csp=True)
            page.set_default_timeout(60_000)
            yield page
        finally:
            browser.close()


def robot_centre_px(png: bytes, rgb: tuple[int, int, int]) -> np.ndarray:
    pixels = np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)
    mask = np.all(np.abs(pixels - np.array(rgb)) <= 8, axis=2)
    assert mask.sum() > 30, f"robot colour {rgb} not on the canvas"
    rows, cols = np.nonzero(mask)
    return np.array([cols.mean(), rows.mean()])


def test_issue_14_live_view_in_chromium(paused_view: LiveView, page, tmp_path: Path) -> None:
    live_view = paused_view
    page.goto(live_view.url)
    page.wait_for_function("document.querySelector('#connection').textContent === 'live'")
    assert "viewed" in page.text_content("#scene-name")
    page.wait_for_function("document.querySelector('#pause').textContent === 'resume'")
    page.click("#pause")  # resume: the run goes on now that the page watches
    page.wait_for_function("document.querySelector(\"#orders tr[data-order='1']\") !== null")
    assert page.is_visible("#controls")  # pause, step and speed for an in-process run
    # the run's speed (4x) is not in the list: the list shows it all the same
    assert page.eval_on_selector("#speed", "s => s.selectedOptions[0]?.textContent") == "4x"

    # the robots move on the canvas between two screenshots
    canvas = page.locator("#map")
    page.wait_for_function(
        "document.querySelector('#orders tr[data-order=\"1\"] td.status').textContent === 'running'"
    )
    first = canvas.screenshot()
    page.wait_for_timeout(3000)
    second = canvas.screenshot()
    moved = np.linalg.norm(
        robot_centre_px(second, ROBOT_COLOURS[0]) - robot_centre_px(first, ROBOT_COLOURS[0])
    )
    assert moved > 5.0, f"amiro1 moved {moved:.1f} px on the canvas in 3 s"

    # a bad station: the mission planner's one-line error, shown under the form
    page.select_option("#order-robot", "amiro2")
    page.fill("#order-station", "Stock 9")
    page.click("#order-submit")
    page.wait_for_function("document.querySelector('#order-message').className === 'error'")
    text = page.text_content("#order-message")
    assert text.startswith("order 2 amiro2 -> Stock 9: failed: unknown station 'Stock 9'")
    assert "stations: Stock 1 (1000)" in text and "\n" not in text

    # an order from the page: queued, then its row turns "succeeded"
    page.fill("#order-station", "testing")
    page.click("#order-submit")
    page.wait_for_function(
        "document.querySelector('#order-message').textContent.startsWith('order 3 amiro2')"
    )
    assert page.text_content("#order-message") == "order 3 amiro2 -> testing: queued"
    row = "#orders tr[data-order='3']"
    page.wait_for_function(
        f"document.querySelector(\"{row}\")?.className === 'succeeded'", timeout=240_000
    )
    assert page.text_content(f"{row} td.status") == "succeeded"

    # a speed from the list: the entry made for 4x goes again
    page.select_option("#speed", "10")
    page.wait_for_function("state.clock.speed === 10")
    speeds = page.eval_on_selector_all("#speed option", "os => os.map(o => o.textContent)")
    assert speeds == ["0.5x", "1x", "2x", "5x", "10x", "20x"], speeds

    # click on amiro1: its details (state, schemas, gains, sensors)
    frame = live_view.feed.frame
    assert frame is not None
    box = canvas.bounding_box()
    assert box is not None
    robot = frame.robot("amiro1")
    x0, y0, x1, y1 = page.evaluate("state.scene.box_m")
    scale = box["width"] / (x1 - x0)
    page.mouse.click(box["x"] + (robot.x_m - x0) * scale, box["y"] + (y1 - robot.y_m) * scale)
    page.wait_for_function("document.querySelector('#robot-name').textContent === 'amiro1'")
    details = page.text_content("#robot-details")
    assert "plan state" in details and "ring" in details and "gains" in details
    assert "move_robot" in page.text_content("#robot-gains")

    shot = tmp_path / "live-view.png"
    page.screenshot(path=str(shot))
    if SCREENSHOT:
        shutil.copyfile(shot, SCREENSHOT)
