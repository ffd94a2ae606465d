"""Shading and pixel colour against an independent numpy rebuild of the image.

The model (include/waveiso/render/shade.h, gamma.h, pixel.h): a headlight, L = -view, so that
the Blinn–Phong half vector is L itself; with n the unit world normal (towards increasing
values) and d the unit world direction of the pixel's ray, ndl = -n·d. Two-sided: ndl < 0 (the
gradient points away from the eye, i.e. the eye is on the low-value side, outside a blob) takes
the front colour (0.90, 0.78, 0.62), ndl >= 0 the back colour (0.55, 0.70, 0.90); then with
a = |ndl| each linear channel is min(base (0.12 + 0.78 a) + 0.35 a^40, 1), and the byte is
round(255 v^(1/2.2)). A hit is opaque (alpha 255); a miss is (0, 0, 0, 0), transparent, and
becomes the background colour round(255 bg) only where png()/save()/--background composite it.

The reference takes the frame's hit mask and float32 normals (their accuracy is checked against
the analytic sphere in test_10) and the pixel rays computed here from DESIGN §1
(render_reference.camera_rays), so what is checked is the shading and the gamma, the use of the
world (not index-space) view direction, and the choice of colour by side.

Tolerance: one grey level. The renderer shades in float32 (a float32 view direction, powf, its
gamma table's float thresholds), the reference in float64 from the same normals; the linear
values differ by ~1e-6 relative, which moves a byte only when it lies that close to a rounding
threshold, and then by one. Such pixels are rare (none observed), so at least 99 % of the
channels must also match exactly: a wrong constant or exponent moves far more than 1 % of them.
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
import pytest
from conftest import BALL_CENTRE, ball, cli, require_module
from render_reference import camera_rays, r2_field, r2_iso, sphere_depth

import waveiso

# shade.h, Material's defaults
FRONT = np.array([0.90, 0.78, 0.62])
BACK = np.array([0.55, 0.70, 0.90])
AMBIENT, DIFFUSE, SPECULAR, SHININESS = 0.12, 0.78, 0.35, 40.0
GAMMA = 1.0 / 2.2  # gamma.h

EXACT_FRACTION = 0.99

# An r^2 field (values increase away from CENTRE) with anisotropic spacing, so that world and
# index directions differ: shading must use the world ones.
SHAPE = (22, 26, 30)  # (nz, ny, nx)
CENTRE = (14.6, 12.3, 10.8)  # (x, y, z) index space
SPACING = (1.1, 0.8, 1.3)
ORIGIN = (2.0, -3.0, 5.0)
RADIUS = 7.0
BACKGROUND = (0.25, 0.6, 0.8)  # 255 bg = (63.75, 153, 204): no ties in the rounding
BACKGROUND_BYTES = (64, 153, 204)


def world(index_point) -> np.ndarray:
    return np.asarray(ORIGIN) + np.asarray(index_point) * np.asarray(SPACING)


def cameras() -> dict[str, waveiso.Camera]:
    c = world(CENTRE)
    return {
        "outside": waveiso.Camera(eye=tuple(c + (28.0, -36.0, 20.0)), target=tuple(c), up=(0, 0, 1), fov_y=25,
                                  width=80, height=60),
        # off-centre, so that |n·d| varies over the image
        "inside": waveiso.Camera(eye=tuple(world((12.0, 14.0, 9.5))), target=tuple(c + (2.0, 1.0, 0.5)),
                                 up=(0, 0, 1), fov_y=80, width=64, height=48),
    }


def shade_reference(normal: np.ndarray, mask: np.ndarray, dirs: np.ndarray) -> tuple[np.ndarray, np.ndarray,
                                                                                        np.ndarray]:
    """(RGBA uint8 image, front mask, |n·d|) of the model above, in float64."""
    n = normal.astype(np.float64)
    ndl = -np.einsum("...i,...i", n, dirs)
    front = ndl < 0
    a = np.abs(ndl)
    base = np.where(front[..., None], FRONT, BACK)
    linear = np.minimum(base * (AMBIENT + DIFFUSE * a)[..., None] + (SPECULAR * a ** SHININESS)[..., None], 1.0)
    rgb = np.floor(255.0 * linear ** GAMMA + 0.5)
    image = np.zeros(mask.shape + (4,), np.uint8)
    image[mask, :3] = rgb[mask].astype(np.uint8)
    image[mask, 3] = 255
    return image, front & mask, np.where(mask, a, np.nan)


def check_image(frame: waveiso.Frame, camera: waveiso.Camera, label: str) -> tuple[np.ndarray, np.ndarray]:
    """frame.image against the reference; returns (front mask, |n·d|) of the hits."""
    _, dirs = camera_rays(camera)
    mask = frame.mask
    expected, front, a = shade_reference(frame.normal, mask, dirs)
    assert mask.any(), label
    np.testing.assert_array_equal(frame.image[..., 3], np.where(mask, 255, 0), err_msg=f"{label}: alpha")
    assert np.all(frame.image[~mask] == 0), f"{label}: a miss is not transparent black"
    diff = np.abs(frame.image.astype(int) - expected.astype(int))
    worst = np.unravel_index(np.argmax(diff), diff.shape)
    assert diff.max() <= 1, (f"{label}: pixel {worst[:2]} channel {worst[2]} is {frame.image[worst]}, the model "
                             f"gives {expected[worst]} (|n.d| = {a[worst[:2]]:.4f}, front = {front[worst[:2]]})")
    exact = np.mean(diff[mask][:, :3] == 0)
    assert exact >= EXACT_FRACTION, f"{label}: only {exact:.1%} of the hit channels match exactly"
    return front[mask], a[mask]


@pytest.fixture(scope="module")
def bowl() -> waveiso.Volume:
    """Values increase outwards: the solid {F > iso} lies outside the sphere."""
    return waveiso.Volume(r2_field(SHAPE, CENTRE), spacing=SPACING, origin=ORIGIN)


@pytest.fixture(scope="module")
def blob() -> waveiso.Volume:
    """Values increase inwards (a density blob): the solid {F > iso} is the ball."""
    return waveiso.Volume(-r2_field(SHAPE, CENTRE), spacing=SPACING, origin=ORIGIN)


@pytest.mark.parametrize("degree", [2, 3])
@pytest.mark.parametrize("view", ["outside", "inside"])
def test01_image_is_the_shading_model(bowl: waveiso.Volume, blob: waveiso.Volume, degree: int, view: str) -> None:
    """Both colours, from outside and from inside the sphere, for fields rising outwards (bowl)
    and inwards (blob). The side is known without the renderer: outside the sphere the bowl's
    gradient faces the eye (back colour) and the blob's points away (front colour); inside, the
    reverse."""
    camera = cameras()[view]
    for name, volume, iso in (("bowl", bowl, r2_iso(RADIUS, degree)), ("blob", blob, -r2_iso(RADIUS, degree))):
        label = f"{name}, degree {degree}, {view}"
        frame = waveiso.Renderer(volume, degree).render(camera, iso=iso)
        assert frame.stats["hits"] > 1000, f"{label}: only {frame.stats['hits']} hits"
        front, a = check_image(frame, camera, label)
        expect_front = (name == "blob") == (view == "outside")
        assert np.all(front == expect_front), f"{label}: {np.mean(front):.1%} of the hits in the front colour"
        # the image spans a range of shades, the specular highlight (|n.d| near 1) included
        assert a.max() > 0.99 and a.min() < 0.75, f"{label}: |n.d| only in [{a.min():.3f}, {a.max():.3f}]"
        if view == "inside":
            assert frame.mask.all(), f"{label}: from inside every ray hits the sphere"


def test02_image_does_not_depend_on_the_threads_or_the_method(bowl: waveiso.Volume) -> None:
    """The sampling method and another thread count shade through the same pixel_value: the same
    model holds for them (their hits and normals differ slightly from the exact method's)."""
    camera = cameras()["outside"]
    renderer = waveiso.Renderer(bowl, 3)
    for kwargs in ({"threads": 1}, {"method": "sampling"}):
        frame = renderer.render(camera, iso=r2_iso(RADIUS, 3), **kwargs)
        check_image(frame, camera, f"{kwargs}")


def test03_miss_pixels_are_the_background(tmp_path: Path, bowl: waveiso.Volume) -> None:
    """Misses: transparent (0, 0, 0, 0) by default; over a background colour, png() and save()
    give exactly round(255 bg) there and the shaded colour, untouched, on every hit (test_09's
    test08 checks the PNG without a background against frame.image, and the misses with one)."""
    pil = require_module("PIL.Image", "pillow")  # required under CI
    camera = cameras()["outside"]
    frame = waveiso.Renderer(bowl, 3).render(camera, iso=r2_iso(RADIUS, 3))
    eye, dirs = camera_rays(camera)
    # the misses are the rays that miss the sphere (the mask itself is checked in test_10)
    depth, margin = sphere_depth(eye, dirs, CENTRE, RADIUS, SPACING, ORIGIN)
    clear = np.abs(margin) > 0.05
    assert np.array_equal(frame.mask[clear], np.isfinite(depth)[clear]) and (~frame.mask).sum() > 1000
    check_image(frame, camera, "outside")  # transparent misses; the PNG without a background is test_09's test08
    for png in (frame.png(BACKGROUND), frame.save(tmp_path / "bg.png", background=BACKGROUND).read_bytes()):
        with pil.open(io.BytesIO(png)) as im:
            assert im.mode == "RGB" and im.size == (camera.width, camera.height)
            rgb = np.asarray(im)
        assert np.all(rgb[~frame.mask] == BACKGROUND_BYTES), np.unique(rgb[~frame.mask].reshape(-1, 3), axis=0)
        np.testing.assert_array_equal(rgb[frame.mask], frame.image[frame.mask, :3])
    with pil.open(io.BytesIO(frame.png((0.0, 0.0, 0.0)))) as black, pil.open(io.BytesIO(frame.png((1, 1, 1)))) as white:
        assert np.all(np.asarray(black)[~frame.mask] == 0) and np.all(np.asarray(white)[~frame.mask] == 255)


def test04_cli_background(tmp_path: Path, raw_file: Path, capsys: pytest.CaptureFixture) -> None:
    """``waveiso render --background``: the model's colours on the hits, the background's bytes
    on the misses, for the camera the API renders the same depth with."""
    pil = require_module("PIL.Image", "pillow")  # required under CI
    eye, target = (40.0, -25.0, 30.0), BALL_CENTRE
    code, _, err = cli(capsys, "render", raw_file, "--iso", "40", "--eye", *eye, "--target", *target, "--fov", "30",
                       "--size", "48x36", "--background", *BACKGROUND, "-o", tmp_path / "bg.png",
                       "--depth", tmp_path / "depth.npy")
    assert code == 0, err
    camera = waveiso.Camera(eye=eye, target=target, up=(0, 0, 1), fov_y=30, width=48, height=36)
    frame = waveiso.Renderer(waveiso.Volume(ball())).render(camera, iso=40.0)
    np.testing.assert_array_equal(np.load(tmp_path / "depth.npy"), frame.depth)  # the same frame
    assert 0 < frame.stats["hits"] < 48 * 36
    _, dirs = camera_rays(camera)
    expected, _, _ = shade_reference(frame.normal, frame.mask, dirs)
    with pil.open(tmp_path / "bg.png") as im:
        assert im.mode == "RGB"
        rgb = np.asarray(im)
    assert np.all(rgb[~frame.mask] == BACKGROUND_BYTES)
    assert np.abs(rgb[frame.mask].astype(int) - expected[frame.mask, :3].astype(int)).max() <= 1


@pytest.mark.parametrize("eye, front", [((2.6, -2.2, 1.4), False), ((0.35, -0.05, 0.2), True)],
                         ids=["outside", "inside"])
def test05_algebraic_surface_shading(eye: tuple[float, float, float], front: bool) -> None:
    """AlgebraicSurface frames shade through the same pixel_value (surface_pixel.h), with the
    gradient of f as the world normal: the same model holds. For this sphere f rises outwards,
    so from outside its hits take the back colour and from inside the front colour."""
    centre = np.array([0.3, -0.2, 0.1])
    surface = waveiso.AlgebraicSurface("(x - 0.3)^2 + (y + 0.2)^2 + (z - 0.1)^2 - 0.64",
                                       box=((-1, -1.5, -1), (1.5, 1, 1.2)))
    camera = waveiso.Camera(eye=eye, target=tuple(centre + 0.1), up=(0, 0, 1), fov_y=45, width=60, height=45)
    frame = surface.render(camera)
    assert frame.stats["hits"] > 500
    sides, a = check_image(frame, camera, f"surface, eye {eye}")
    assert np.all(sides == front), f"{np.mean(sides):.1%} of the hits in the front colour"
    assert a.max() > 0.99


def test06_head_on_colours() -> None:
    """Known values, worked by hand from shade.h and gamma.h: where the surface faces the eye
    squarely (|n·d| = 1) a channel is min(0.9 base + 0.35, 1), so the front colour gives
    (1, 1, 0.908) -> (255, 255, 244) and the back colour (0.845, 0.98, 1) -> (236, 253, 255).
    A plane F = x seen head-on through a 0.5 degree field of view (|n·d| > 0.9999: the
    specular term moves by < 5e-4, below a grey level), from either side."""
    volume = waveiso.Volume(np.broadcast_to(np.arange(12.0), (10, 11, 12)).copy())  # F = x
    for sign, colour in ((1.0, (255, 255, 244)), (-1.0, (236, 253, 255))):
        # sign 1: looking along +x, the gradient points away from the eye: the front colour
        camera = waveiso.Camera(eye=(5.5 - 20.0 * sign, 5.0, 4.5), target=(5.5, 5.0, 4.5), up=(0, 0, 1), fov_y=0.5,
                                width=8, height=6)
        frame = waveiso.Renderer(volume, 1).render(camera, iso=5.5)
        assert frame.mask.all()
        check_image(frame, camera, f"plane, sign {sign}")
        assert np.all(frame.image[..., :3] == colour), np.unique(frame.image.reshape(-1, 4), axis=0)
