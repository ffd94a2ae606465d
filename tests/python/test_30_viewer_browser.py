"""The viewer in a real headless browser (Debian's chromium, driven by Selenium through
chromedriver): the page loads, draws the first frame, the isovalue slider and a mouse orbit
change the image (with previews while dragging), the keyboard orbits and zooms, switching the method re-renders and disables
what does not apply, the screenshot button saves a non-blank PNG, and a renderer that takes an
``lod`` keyword gets its slider, which starts off and is switched on by its check box (and a
renderer without wavelet levels gets none).

Chromium and chromedriver come from apt (scripts/bootstrap --with-browser installs them when run
as root; $WAVEISO_CHROMIUM and $WAVEISO_CHROMEDRIVER point elsewhere), Selenium from
requirements-dev.txt. Without them the tests skip on a user's machine, but fail in
CI (CI=true or WAVEISO_REQUIRE_SHARED_DATA=1): the browser test must never skip silently there.
"""

from __future__ import annotations

import base64
import io
import os
import shutil
import time
from pathlib import Path

import numpy as np
import pytest

import waveiso
from waveiso.volumes import BUCKYBALL_ISO, buckyball


def _missing(what: str) -> None:
    message = f"browser test: {what}"
    if os.environ.get("CI") == "true" or os.environ.get("WAVEISO_REQUIRE_SHARED_DATA") == "1":
        pytest.fail(message + " (required in CI: run scripts/bootstrap --with-browser as root)")
    pytest.skip(message)


def _find(names: tuple[str, ...], variable: str) -> str | None:
    override = os.environ.get(variable)
    if override:
        return override if Path(override).is_file() else None
    return next((path for path in map(shutil.which, names) if path), None)


TIMEOUT_S = 90.0  # generous: two shared cores render while chromium runs


@pytest.fixture(scope="module")
def browser(tmp_path_factory: pytest.TempPathFactory):
    try:
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service
    except ImportError:
        _missing("selenium is not installed (pip install -r requirements-dev.txt)")
    try:
        import aiohttp  # noqa: F401
        import PIL  # noqa: F401
    except ImportError:
        _missing("the viewer's packages (aiohttp, Pillow) are not installed")
    chromium = _find(("chromium", "chromium-browser"), "WAVEISO_CHROMIUM")
    driver_path = _find(("chromedriver",), "WAVEISO_CHROMEDRIVER")
    if chromium is None or driver_path is None:
        _missing("chromium and chromedriver not found (apt-get install chromium chromium-driver)")
    downloads = tmp_path_factory.mktemp("downloads")
    options = webdriver.ChromeOptions()
    options.binary_location = chromium
    for argument in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage", "--disable-gpu",
                     "--window-size=900,640", "--force-device-scale-factor=1"):
        options.add_argument(argument)
    options.add_experimental_option("prefs", {"download.default_directory": str(downloads),
                                              "download.prompt_for_download": False})
    driver = webdriver.Chrome(service=Service(driver_path), options=options)  # no Selenium Manager download
    driver.execute_cdp_cmd("Browser.setDownloadBehavior", {"behavior": "allow", "downloadPath": str(downloads)})
    driver.set_script_timeout(TIMEOUT_S)
    driver.downloads = downloads
    try:
        yield driver
    finally:
        driver.quit()


@pytest.fixture(scope="module")
def viewer():
    from waveiso.viewer import Viewer

    with Viewer(buckyball(32).astype(np.float32), iso=BUCKYBALL_ISO, name="bucky") as v:
        yield v


def wait_for(driver, condition: str, timeout: float = TIMEOUT_S):
    """Poll a JavaScript expression until it is truthy; returns its value."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        value = driver.execute_script(f"return {condition};")
        if value:
            return value
        time.sleep(0.05)
    raise AssertionError(f"timed out waiting for {condition}; errors: "
                         f"{driver.execute_script('return window.waveisoViewer && window.waveisoViewer.errors')}")


LATEST_FULL = "(h => h.last && !h.last.preview && h.last.seq === h.state.seq && h.state.want === null)(window.waveisoViewer)"


def wait_full_frame(driver, after: int) -> dict:
    wait_for(driver, f"window.waveisoViewer.fullFrames > {after} && {LATEST_FULL}")
    return driver.execute_script("return window.waveisoViewer.last")


def full_frames(driver) -> int:
    return driver.execute_script("return window.waveisoViewer.fullFrames")


def canvas_pixels(driver) -> np.ndarray:
    from PIL import Image

    url = driver.execute_script("return document.getElementById('frame').toDataURL('image/png')")
    return np.asarray(Image.open(io.BytesIO(base64.b64decode(url.split(",", 1)[1]))).convert("RGB")).astype(int)


def drag(driver, element, steps: list[tuple[int, int]], start: tuple[int, int] = (0, 0)) -> None:
    """Press on the element (offset from its centre), move in steps with pauses (so the page sends
    previews), release."""
    from selenium.webdriver.common.action_chains import ActionChains

    actions = ActionChains(driver).move_to_element_with_offset(element, *start).click_and_hold()
    for dx, dy in steps:
        actions = actions.move_by_offset(dx, dy).pause(0.15)
    actions.release().perform()


@pytest.fixture
def page(browser, viewer):
    """The page, freshly loaded (every test starts from the initial view and isovalue)."""
    browser.get(viewer.url)
    wait_full_frame(browser, 0)
    return browser


def test01_first_frame(page) -> None:
    header = page.execute_script("return window.waveisoViewer.last")
    state = page.execute_script("return [window.waveisoViewer.state.width, window.waveisoViewer.state.height]")
    assert (header["width"], header["height"]) == tuple(state) and header["stats"]["hits"] > 0
    pixels = canvas_pixels(page)
    assert pixels.shape[:2] == (state[1], state[0]) and pixels.std() > 10  # a surface, not a blank canvas
    assert page.execute_script("return window.waveisoViewer.errors") == []
    assert "fps" in page.find_element("id", "fps").text and page.find_element("id", "stats").text


def test02_iso_slider_changes_the_image(page) -> None:
    before_pixels, before = canvas_pixels(page), full_frames(page)
    previews = page.execute_script("return window.waveisoViewer.previewFrames")
    slider = page.find_element("id", "iso")
    lo, hi = page.execute_script("return window.waveisoViewer.state.config.volume.value_range")
    width = slider.size["width"]
    thumb = round(((BUCKYBALL_ISO - lo) / (hi - lo) - 0.5) * width)  # press on the thumb, not beside it
    drag(page, slider, [(round(0.04 * width), 0)] * 3, start=(thumb, 0))  # about a tenth of the range
    header = wait_full_frame(page, before)
    assert BUCKYBALL_ISO + 0.03 * (hi - lo) < header["iso"] < BUCKYBALL_ISO + 0.25 * (hi - lo)
    assert header["stats"]["hits"] > 0  # still a surface, a thinner one
    assert float(slider.get_attribute("value")) == pytest.approx(header["iso"])
    assert page.execute_script("return window.waveisoViewer.previewFrames") > previews  # previews while dragging
    change = np.abs(canvas_pixels(page) - before_pixels).mean()
    assert change > 2.0, change  # a higher isovalue: thinner atoms and bonds


def test03_mouse_orbit_changes_the_view(page) -> None:
    canvas = page.find_element("id", "frame")
    before_pixels, before = canvas_pixels(page), full_frames(page)
    azimuth = page.execute_script("return window.waveisoViewer.state.orbit.azimuth")
    drag(page, canvas, [(30, 10)] * 3)
    wait_full_frame(page, before)
    assert page.execute_script("return window.waveisoViewer.state.orbit.azimuth") < azimuth - 0.5
    assert np.abs(canvas_pixels(page) - before_pixels).mean() > 2.0
    # Double-click: back to the initial view.
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.keys import Keys

    before = full_frames(page)
    ActionChains(page).double_click(canvas).perform()
    wait_full_frame(page, before)
    assert page.execute_script("return window.waveisoViewer.state.orbit.azimuth") == 0
    # The keyboard, on the focused image: two steps of 5 degrees, then one full frame.
    before, distance = full_frames(page), page.execute_script("return window.waveisoViewer.state.orbit.distance")
    canvas.send_keys(Keys.ARROW_LEFT, Keys.ARROW_LEFT, "-")
    wait_full_frame(page, before)
    orbit = page.execute_script("return window.waveisoViewer.state.orbit")
    assert orbit["azimuth"] == pytest.approx(np.radians(10)) and orbit["distance"] == pytest.approx(distance * 1.1)


def test04_method_switch(page) -> None:
    from selenium.webdriver.support.ui import Select

    before = full_frames(page)
    Select(page.find_element("id", "control-method")).select_by_visible_text("sampling + bisection")
    header = wait_full_frame(page, before)
    assert header["stats"]["method"] == "sampling" and header["params"]["method"] == "sampling"
    assert not page.find_element("id", "control-rootfinder").is_enabled()
    assert page.find_element("id", "control-sampling_step").is_enabled()
    before = full_frames(page)
    Select(page.find_element("id", "control-method")).select_by_visible_text("exact (first root)")
    assert wait_full_frame(page, before)["stats"]["method"] == "exact"
    assert page.find_element("id", "control-rootfinder").is_enabled()


def test05_screenshot_button(page) -> None:
    from PIL import Image

    page.find_element("id", "screenshot").click()
    wait_for(page, "window.waveisoViewer.screenshots >= 1")
    end = time.monotonic() + TIMEOUT_S
    files: list[Path] = []
    while time.monotonic() < end and not files:
        files = [p for p in page.downloads.iterdir() if p.suffix == ".png"]  # not .crdownload
        time.sleep(0.1)
    assert len(files) == 1 and files[0].name.startswith("bucky_iso"), files
    image = np.asarray(Image.open(files[0]))
    width, height = page.execute_script("return [window.waveisoViewer.state.width, window.waveisoViewer.state.height]")
    assert image.shape == (height, width, 3) and image.std() > 10
    # And the browser's own screenshot of the whole page is not blank either.
    shot = np.asarray(Image.open(io.BytesIO(page.get_screenshot_as_png())).convert("RGB")).astype(int)
    assert shot.std() > 10 and len(np.unique(shot.reshape(-1, 3), axis=0)) > 100


def test06_lod_slider_appears_when_the_renderer_takes_lod(browser) -> None:
    from waveiso.viewer import Viewer

    class LodRenderer(waveiso.Renderer):  # the shape of a wavelet renderer: render(..., lod=)
        def render(self, camera, iso, rootfinder="lr81", composition="sb2", method="exact", backend="cpu", *,
                   degree=None, sampling_step=None, lod=0.0):
            return super().render(camera, iso, rootfinder, composition, method, backend, degree=degree,
                                  sampling_step=sampling_step)

    renderer = LodRenderer(waveiso.Volume(buckyball(24).astype(np.float32)))
    with Viewer(renderer, iso=BUCKYBALL_ISO) as v:
        browser.get(v.url)
        wait_full_frame(browser, 0)
        slider = browser.find_element("id", "control-lod")
        assert slider.get_attribute("type") == "range" and slider.is_enabled()
        before = full_frames(browser)
        drag(browser, slider, [(20, 0)] * 2)
        assert wait_full_frame(browser, before)["params"]["lod"] > 0


def test07_lod_starts_off_and_its_check_box_switches_it(page, viewer) -> None:
    toggle = page.find_element("id", "control-lod-on")
    slider = page.find_element("id", "control-lod")
    assert not toggle.is_selected() and toggle.is_enabled() and not slider.is_enabled()
    first = page.execute_script("return window.waveisoViewer.last")
    assert first["params"]["lod"] is None and first["stats"]["lod"] is None  # plain frames, no hierarchy
    before = full_frames(page)
    toggle.click()
    on = wait_full_frame(page, before)
    assert on["params"]["lod"] == on["stats"]["lod"] == 0.0 and slider.is_enabled()
    before = full_frames(page)
    toggle.click()
    assert wait_full_frame(page, before)["stats"]["lod"] is None and not slider.is_enabled()


def test08_no_lod_control_without_wavelet_levels(browser) -> None:
    from waveiso.viewer import Viewer

    renderer = waveiso.Renderer(waveiso.Volume(buckyball(24).astype(np.float32)), levels=0)
    with Viewer(renderer, iso=BUCKYBALL_ISO) as v:
        browser.get(v.url)
        header = wait_full_frame(browser, 0)  # frames, not "this renderer has no wavelet levels"
        assert header["stats"]["hits"] > 0 and "lod" not in header["params"]
        assert not browser.find_elements("id", "control-lod") and not browser.find_elements("id", "control-colour")
