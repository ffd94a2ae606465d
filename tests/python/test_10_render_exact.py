"""Rendered depth and normals against surfaces whose intersections are known exactly.

* r^2 field F_i = |i - c|^2: for degree 2 and 3 the B-spline is |x - c|^2 + (d+1)/4, so the
  isosurface is the sphere of radius R = sqrt(iso - (d+1)/4) around c in index space — an
  ellipsoid in world space with anisotropic spacing, intersected analytically per ray. The
  normal is the world gradient 2 (x - c)/s, normalised.
* linear field: a plane for every degree (B-splines reproduce linear functions), exact on the
  whole box for degree 1 and wherever no clamped coefficient is read for degrees 2 and 3.
Both stay clear of the clamped border (DESIGN §1), where the fields are not exact.

Tolerances (measured, then given a margin of about 4): the renderer works in float32 with a
cell-local root tolerance of 1e-5; depths are within 1e-4 world units of the analytic ones
(observed <= 3e-5, and 1.2e-4 for rays that graze the sphere within 0.05 voxels), normals within
0.1 degree (observed 0.035: float32 gradients of coefficients ~600). Hit masks agree exactly
except on rays that pass within GRAZE voxels of tangency, where a double root may go either way.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from render_reference import (
    box_entry,
    camera_rays,
    grid_xyz,
    r2_field,
    r2_iso,
    sphere_depth,
    sphere_normals,
    to_index,
)

import waveiso

SHAPE = (26, 30, 34)  # (nz, ny, nx): every extent different
CENTRE = (16.3, 14.6, 12.4)  # (x, y, z) index space
SPACING = (0.8, 1.0, 1.3)
ORIGIN = (-5.0, 2.0, 10.0)
RADIUS = 7.0  # the sphere spans [9.3, 23.3] x [7.6, 21.6] x [5.4, 19.4], clear of the border
DEPTH_TOL = 1e-4  # world units, non-grazing rays
GRAZE_TOL = 5e-4  # world units, rays within GRAZE of tangency
GRAZE = 0.05  # voxels
NORMAL_TOL_DEG = 0.1


def world(index_point) -> np.ndarray:
    return np.asarray(ORIGIN) + np.asarray(index_point) * np.asarray(SPACING)


@pytest.fixture(scope="module")
def sphere_volume() -> waveiso.Volume:
    return waveiso.Volume(r2_field(SHAPE, CENTRE), spacing=SPACING, origin=ORIGIN)


def sphere_cameras() -> dict[str, waveiso.Camera]:
    c = world(CENTRE)
    return {
        "outside": waveiso.Camera(eye=c + (30.0, -40.0, 25.0), target=c, up=(0, 0, 1), fov_y=22, width=120,
                                  height=90),
        "eye at the centre": waveiso.Camera(eye=c, target=c + (1.0, 0.3, 0.2), up=(0, 0, 1), fov_y=90, width=96,
                                            height=72),
        "eye in the volume, outside the sphere": waveiso.Camera(eye=world((30.0, 25.0, 20.0)), target=c,
                                                                up=(0, 0, 1), fov_y=70, width=96, height=72),
    }


def check_against_sphere(frame: waveiso.Frame, camera: waveiso.Camera, radius: float, label: str,
                         depth_tol: float = DEPTH_TOL, graze_tol: float = GRAZE_TOL) -> None:
    eye, dirs = camera_rays(camera)
    expected, margin = sphere_depth(eye, dirs, CENTRE, radius, SPACING, ORIGIN)
    hit = np.isfinite(expected)
    grazing = np.abs(margin) < GRAZE
    mismatch = (frame.mask != hit) & ~grazing
    assert not mismatch.any(), f"{label}: {mismatch.sum()} pixels differ in hit/miss away from the silhouette"
    both = frame.mask & hit
    err = np.abs(np.where(both, frame.depth, 0.0) - np.where(both, expected, 0.0))
    assert err[both & ~grazing].max() <= depth_tol, f"{label}: depth error {err[both & ~grazing].max():.3g}"
    if (both & grazing).any():
        assert err[both & grazing].max() <= graze_tol, f"{label}: grazing depth error {err[both & grazing].max():.3g}"
    normals = sphere_normals(eye, dirs, expected, CENTRE, SPACING, ORIGIN)
    cos = np.clip(np.einsum("...i,...i", normals[both], frame.normal[both].astype(np.float64)), -1.0, 1.0)
    worst = np.degrees(np.arccos(cos)).max()
    assert worst <= NORMAL_TOL_DEG, f"{label}: normal off by {worst:.3g} degrees"


@pytest.mark.parametrize("degree", [2, 3])
@pytest.mark.parametrize("view", list(sphere_cameras()))
def test01_r2_field_is_the_exact_sphere(sphere_volume: waveiso.Volume, degree: int, view: str) -> None:
    camera = sphere_cameras()[view]
    frame = waveiso.Renderer(sphere_volume, degree).render(camera, iso=r2_iso(RADIUS, degree))
    assert frame.stats["hits"] > 1000, f"{view}: only {frame.stats['hits']} hits"
    if view == "eye at the centre":  # inside the sphere every ray hits it from within
        assert frame.mask.all()
        # Seen from inside, the normals point away from the eye (values increase outwards).
        _, dirs = camera_rays(camera)
        assert np.all(np.einsum("...i,...i", frame.normal, dirs) > 0)
    check_against_sphere(frame, camera, RADIUS, f"degree {degree}, {view}")


@pytest.mark.parametrize("degree", [2, 3])
def test02_sphere_radius_follows_the_isovalue(sphere_volume: waveiso.Volume, degree: int) -> None:
    """The (d+1)/4 offset is exact: the radius tracks sqrt(iso - (d+1)/4) for several radii."""
    camera = sphere_cameras()["outside"]
    renderer = waveiso.Renderer(sphere_volume, degree)
    for radius in (2.5, 4.0, 5.5):
        frame = renderer.render(camera, iso=r2_iso(radius, degree))
        check_against_sphere(frame, camera, radius, f"degree {degree}, radius {radius}")


PLANE_SHAPE = (18, 22, 26)
PLANE_SPACING = (1.0, 0.7, 1.4)
PLANE_ORIGIN = (3.0, -2.0, 1.0)


@pytest.mark.parametrize("degree", [1, 2, 3])
@pytest.mark.parametrize("normal", [(0.6, -0.5, 0.8), (1.0, 0.0, 0.0), (-0.2, 0.9, -0.3)])
def test03_linear_field_is_the_exact_plane(degree: int, normal: tuple[float, float, float]) -> None:
    a = np.array(normal)
    centre = np.array(PLANE_SHAPE[::-1]) / 2.0 - 0.5
    b = -a @ centre
    x, y, z = grid_xyz(PLANE_SHAPE)
    volume = waveiso.Volume(a[0] * x + a[1] * y + a[2] * z + b, spacing=PLANE_SPACING, origin=PLANE_ORIGIN)
    lo, hi = (np.array(c) for c in volume.bounds)
    iso = 0.7
    camera = waveiso.Camera(eye=(lo + hi) / 2 + (25.0, -30.0, 35.0), target=(lo + hi) / 2, up=(0, 0, 1), fov_y=40,
                            width=100, height=75)
    frame = waveiso.Renderer(volume, degree).render(camera, iso=iso)

    eye, dirs = camera_rays(camera)
    o = to_index(eye, PLANE_SPACING, PLANE_ORIGIN)
    d = dirs / np.asarray(PLANE_SPACING)  # index-space direction per unit world distance
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (iso - b - o @ a) / (d @ a)
    p = o + np.where(np.isfinite(t), t, 0.0)[..., None] * d
    n = np.array(PLANE_SHAPE[::-1]) - 1.0
    in_box = np.all((p >= 0) & (p <= n), axis=-1) & (t >= 0)
    expected = np.where(in_box, t, np.inf)
    label = f"degree {degree}, plane normal {normal}"
    if degree == 1:  # exact on the whole box: every pixel
        assert np.array_equal(frame.mask, in_box), f"{label}: {np.sum(frame.mask != in_box)} hit/miss differences"
        checked = in_box
    else:  # exact away from the border, on rays that enter the box well clear of the plane
        entry = box_entry(o, d, np.zeros(3), n)
        at_entry = o + np.where(np.isfinite(entry), entry, 0.0)[..., None] * d
        checked = (np.all((p >= 2) & (p <= n - 2), axis=-1) & (t >= 0) & (np.abs(at_entry @ a + b - iso) > 1.0))
        assert checked.sum() > 300, f"{label}: only {checked.sum()} pixels to check"
        assert frame.mask[checked].all(), f"{label}: {np.sum(~frame.mask[checked])} interior hits missed"
    err = np.abs(frame.depth[checked] - expected[checked]).max()
    assert err <= DEPTH_TOL, f"{label}: depth error {err:.3g}"
    g = a / np.asarray(PLANE_SPACING)
    np.testing.assert_allclose(frame.normal[checked], np.broadcast_to(g / np.linalg.norm(g), (checked.sum(), 3)),
                               atol=1e-5, err_msg=label)


def test04_empty_volume_and_isovalues_outside_the_range() -> None:
    """An all-zero volume at iso 0.5, and a real one at isovalues beyond its range: a warning
    and an empty frame, not an error."""
    camera = waveiso.Camera(eye=(30.0, -20.0, 15.0), target=(4.5, 4.0, 3.5), fov_y=40, width=48, height=36)
    cases = [(np.zeros((8, 9, 10), np.uint8), 0.5), (r2_field((8, 9, 10), (4.5, 4.0, 3.5)), -1.0),
             (r2_field((8, 9, 10), (4.5, 4.0, 3.5)), 1e6), (r2_field((8, 9, 10), (4.5, 4.0, 3.5)), float("inf"))]
    for samples, iso in cases:
        renderer = waveiso.Renderer(waveiso.Volume(samples))
        with pytest.warns(waveiso.IsoOutsideRangeWarning, match="outside the volume's value range"):
            frame = renderer.render(camera, iso=iso)
        assert frame.stats["hits"] == 0 and np.all(np.isposinf(frame.depth)), iso
        assert not frame.image.any() and not frame.normal.any()


def constant_cases(values: tuple[float, ...]) -> list:
    return [pytest.param(value, degree, eye, id=f"{value:g}-degree{degree}-{where}")
            for value in values for degree in (1, 2, 3)
            for eye, where in (((20.0, -15.0, 9.0), "outside"), ((4.0, 6.0, 2.0), "inside"))]


def check_constant_volume(value: float, degree: int, eye: tuple[float, float, float]) -> None:
    volume = waveiso.Volume(np.full((6, 7, 8), value, np.float32), spacing=(1.0, 2.0, 0.5), origin=(1, 1, 1))
    lo, hi = (np.array(c) for c in volume.bounds)
    camera = waveiso.Camera(eye=eye, target=(lo + hi) / 2 + 0.1, fov_y=60, width=48, height=36)
    e, dirs = camera_rays(camera)
    expected = box_entry(e, dirs, lo, hi)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")  # inside the range [value, value], at both of its ends
        frame = waveiso.Renderer(volume, degree).render(camera, iso=value)
    assert [(w.category, str(w.message)) for w in caught] == [
        (waveiso.IsoAtRangeEndWarning, f"iso {value:g} is the value of every sample: the whole box is on the surface "
                                       "and is drawn as a solid")]
    label = f"value {value:g}, degree {degree}, eye {eye}"
    assert np.array_equal(frame.mask, np.isfinite(expected)), f"{label}: {np.sum(frame.mask != np.isfinite(expected))}"
    err = np.abs(frame.depth[frame.mask] - expected[frame.mask]).max()
    assert err <= DEPTH_TOL, f"{label}: first hit {err:.3g} world units beyond the box entry"
    np.testing.assert_allclose(frame.normal[frame.mask], -dirs[frame.mask], atol=1e-5, err_msg=label)
    with pytest.warns(waveiso.IsoOutsideRangeWarning):
        assert waveiso.Renderer(volume, degree).render(camera, iso=value + 0.5).stats["hits"] == 0


def test04b_isovalue_at_an_end_of_the_range() -> None:
    """A zero background at iso 0, or a block's top value: the regions of that value are drawn
    as solids, with a warning that says so (one of the range's ends, strictly inside: none)."""
    samples = np.zeros((8, 9, 10), np.float32)
    samples[2:6, 3:7, 3:8] = 4.0
    renderer = waveiso.Renderer(waveiso.Volume(samples))
    camera = waveiso.Camera(eye=(30.0, -20.0, 15.0), target=(4.5, 4.0, 3.5), fov_y=40, width=24, height=18)
    for iso, end in ((0.0, "smallest"), (4.0, "largest")):
        with pytest.warns(waveiso.IsoAtRangeEndWarning, match=rf"^iso {iso:g} is the volume's {end} value: regions "
                                                              r"where the samples all equal it are drawn as solids"):
            renderer.render(camera, iso=iso)
    assert issubclass(waveiso.IsoAtRangeEndWarning, waveiso.IsoValueWarning)
    assert issubclass(waveiso.IsoOutsideRangeWarning, waveiso.IsoValueWarning)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert renderer.render(camera, iso=2.0).stats["hits"] > 0


@pytest.mark.parametrize(("value", "degree", "eye"), constant_cases((0.0, 7.0, 200.0)))
def test05_constant_volume(value: float, degree: int, eye: tuple[float, float, float]) -> None:
    """A constant field equals its value on the whole box: the first hit is where the ray enters
    the box (0 for an eye inside it), the normal faces the eye (zero gradient). Any other
    isovalue is outside the range."""
    check_constant_volume(value, degree, eye)


@pytest.mark.parametrize("degree", [2, 3])
def test06_sampling_agrees_with_exact_on_a_smooth_sphere(sphere_volume: waveiso.Volume, degree: int) -> None:
    """The baseline finds the same sphere: depths within its bisection-refined step
    (step x smallest spacing / 2^bisections, plus the exact method's own tolerance), and only
    rays that cross the sphere along a chord shorter than a step may miss it (never the other
    way round)."""
    camera = sphere_cameras()["outside"]
    eye, dirs = camera_rays(camera)
    expected, margin = sphere_depth(eye, dirs, CENTRE, RADIUS, SPACING, ORIGIN)
    renderer = waveiso.Renderer(sphere_volume, degree)
    exact = renderer.render(camera, iso=r2_iso(RADIUS, degree))
    for step in (1.0, 0.5, 0.25):
        sampled = renderer.render(camera, iso=r2_iso(RADIUS, degree), method="sampling", sampling_step=step)
        assert sampled.stats["method"] == "sampling" and sampled.stats["sampling_step"] == step
        label = f"degree {degree}, step {step}"
        assert not (sampled.mask & ~exact.mask).any(), f"{label}: hits where the exact method misses"
        lost = exact.mask & ~sampled.mask
        chord = 2.0 * np.sqrt(np.maximum(RADIUS ** 2 - (RADIUS + margin) ** 2, 0.0))  # index units
        # A step of step x min(SPACING) in t is at most `step` long in index units.
        assert np.all(chord[lost] < step), f"{label}: lost rays with chords up to {chord[lost].max():.3g}"
        both = exact.mask & sampled.mask
        bound = step * min(SPACING) / 2 ** sampled.stats["bisections"] + DEPTH_TOL
        diff = np.abs(sampled.depth[both] - exact.depth[both]).max()
        assert diff <= bound, f"{label}: sampled depth differs by {diff:.3g} (bound {bound:.3g})"
        assert np.abs(sampled.depth[both] - expected[both]).max() <= bound, label


def test07_output_does_not_depend_on_the_thread_count(sphere_volume: waveiso.Volume) -> None:
    camera = sphere_cameras()["eye in the volume, outside the sphere"]
    frames = [waveiso.Renderer(sphere_volume, 3, threads=n).render(camera, iso=r2_iso(RADIUS, 3)) for n in (1, 2, 3)]
    frames.append(waveiso.Renderer(sphere_volume, 3, threads=1).render(camera, iso=r2_iso(RADIUS, 3), threads=4))
    assert [f.stats["threads"] for f in frames] == [1, 2, 3, 4]
    for f in frames[1:]:
        for name in ("depth", "normal", "image"):
            assert np.array_equal(getattr(f, name), getattr(frames[0], name)), name
