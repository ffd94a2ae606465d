"""Jupyter display: a Frame shows inline as PNG (``_repr_png_``) or as HTML with its figures
(``_repr_html_``), both the frame's own pixels; a Viewer shows its page in an iframe."""

from __future__ import annotations

import base64
import io
import re

import numpy as np
import pytest
from conftest import require_module
from PIL import Image

import waveiso
from waveiso.volumes import BUCKYBALL_ISO, buckyball


@pytest.fixture(scope="module")
def frame() -> waveiso.Frame:
    volume = waveiso.Volume(buckyball(24).astype(np.float32))
    return waveiso.Renderer(volume).render(waveiso.Camera.framing(volume, 48, 36), iso=BUCKYBALL_ISO)


def test01_png(frame: waveiso.Frame) -> None:
    shown = np.asarray(Image.open(io.BytesIO(frame._repr_png_())))
    np.testing.assert_array_equal(shown, frame.image)  # RGBA, transparent where rays miss
    assert frame.mask.any() and (~frame.mask).any()


def test02_html(frame: waveiso.Frame) -> None:
    html = frame._repr_html_()
    match = re.fullmatch(r'<figure style="[^"]*"><img src="data:image/png;base64,([A-Za-z0-9+/=]+)" alt="waveiso '
                         r'frame"><figcaption style="[^"]*">(.*)</figcaption></figure>', html)
    assert match, html[:200]
    assert base64.b64decode(match.group(1)) == frame._repr_png_()
    assert match.group(2) == repr(frame).replace("<", "&lt;").replace(">", "&gt;")
    assert "48x36" in match.group(2) and f"{frame.stats['hits']} hits" in match.group(2)


def test03_viewer_iframe() -> None:
    require_module("aiohttp")
    from waveiso.viewer import Viewer

    with Viewer(buckyball(16).astype(np.float32)) as viewer:
        html = viewer._repr_html_()
        assert html.startswith(f'<iframe src="http://127.0.0.1:{viewer.port}/"') and html.endswith("</iframe>")
        assert repr(viewer) == f"<waveiso.viewer.Viewer volume at {viewer.url}>"
    assert repr(viewer) == "<waveiso.viewer.Viewer volume at closed>"
