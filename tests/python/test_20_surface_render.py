"""waveiso.AlgebraicSurface: depth maps against the first roots of the ray polynomials solved in
mpmath at 30 digits (random cameras, the eye outside and inside the box), the closed-form sphere,
our method against the frustum form [RS08], every root finder and composition, the Frame it
returns, and its errors."""

from __future__ import annotations

import math

import numpy as np
import pytest
from surface_reference import clip, first_root, ray_polynomial, term_scale

import waveiso
from waveiso.surface_examples import EXAMPLES

FLOAT_EPS = float(np.finfo(np.float32).eps)
SPHERE_C, SPHERE_R = np.array([0.3, -0.2, 0.1]), 0.8


def sphere_surface(**kwargs) -> waveiso.AlgebraicSurface:
    cx, cy, cz = SPHERE_C
    text = f"(x - {cx})^2 + (y - ({cy}))^2 + (z - {cz})^2 - {SPHERE_R ** 2}"
    return waveiso.AlgebraicSurface(text, box=((-1, -1.5, -1), (1.5, 1, 1.2)), **kwargs)


def random_camera(rng: np.random.Generator, box, inside: bool, size=(20, 15)) -> waveiso.Camera:
    lo, hi = np.array(box[0]), np.array(box[1])
    centre = (lo + hi) / 2
    if inside:
        eye = lo + rng.uniform(0.2, 0.8, 3) * (hi - lo)
        target = eye + rng.normal(size=3)
    else:
        eye = centre + rng.normal(size=3) / 1.0 * np.linalg.norm(hi - lo) * 1.5
        target = centre + rng.uniform(-0.2, 0.2, 3) * (hi - lo)
    return waveiso.Camera(eye=tuple(eye), target=tuple(target), up=(0, 0, 1), fov_y=float(rng.uniform(30, 70)),
                          width=size[0], height=size[1])


def check_against_mpmath(surface: waveiso.AlgebraicSurface, camera: waveiso.Camera, **render) -> int:
    """Every pixel of a render against the exact first root in the box; returns the rays checked.

    A hit must be within the float pipeline's error of the root: the rounding of f there (the
    term sizes times a multiple of the degree and float epsilon) over |g'|, plus float ray
    arithmetic (1e-5 relative). Hit/miss may differ only where that bound is large (grazing
    rays, double roots) or the root is that close to an end of the segment in the box."""
    frame = surface.render(camera, **render)
    directions = camera.directions()
    eye = np.array(camera.eye)
    c = surface.coefficients
    degree = surface.degree
    checked = 0
    for r in range(camera.height):
        for col in range(camera.width):
            got = float(frame.depth[r, col])
            d = directions[r, col]
            segment = clip(eye, d, *surface.box)
            if segment is None:
                assert math.isinf(got), (r, col, got)
                continue
            g = ray_polynomial(c, eye, d)
            root = first_root(g, *segment)
            length = segment[1] - segment[0]
            if root.t is None:
                if not math.isinf(got):  # a hit without a root: only at a near-contact
                    near = surface.evaluate(eye + got * d)
                    assert abs(near) <= 1e-4 * term_scale(c, eye + got * d) + 1e-9, (r, col, got)
                continue
            point = eye + root.t * d
            noise = 64 * max(degree, 1) * FLOAT_EPS * term_scale(c, point)
            allowed = noise / max(root.slope, 1e-300) + 1e-5 * (abs(root.t) + length)
            if math.isinf(got):
                assert allowed > 1e-3 * length or root.margin < allowed + 1e-4 * length, (r, col, root)
                continue
            assert abs(got - root.t) <= max(allowed, 1e-6), (r, col, got, root.t, allowed)
            checked += 1
    return checked


@pytest.mark.parametrize("name", ["fig4a", "fig4b", "fig4c"])
def test01_depth_matches_mpmath_roots(name: str) -> None:
    rng = np.random.default_rng(sum(map(ord, name)))
    surface = waveiso.AlgebraicSurface.example(name)
    checked = 0
    size = (20, 15) if surface.degree < 9 else (14, 11)  # mpmath's roots of degree 9 are the slow part
    for trial in range(3):
        camera = random_camera(rng, surface.box, inside=trial == 2, size=size)
        # the default tolerance mode, and the paper's Figure 4 setting (fixed 6(d+1) iterations)
        checked += check_against_mpmath(surface, camera, tolerance=0 if trial == 1 else None)
    assert checked > 30, checked


def test02_random_polynomials_match_mpmath_roots() -> None:
    rng = np.random.default_rng(2)
    for trial in range(3):
        c = np.where(rng.random((3, 3, 4)) < 0.5, rng.uniform(-1, 1, (3, 3, 4)), 0.0)
        c[0, 0, 0] = -0.3
        surface = waveiso.AlgebraicSurface(c, box=((-1, -0.5, -2), (1.5, 1, 1)))
        for method in ("exact", "frustum"):
            check_against_mpmath(surface, random_camera(rng, surface.box, inside=trial == 0, size=(12, 9)),
                                 method=method, tolerance=1e-6)


def sphere_depth(eye: np.ndarray, d: np.ndarray) -> float:
    o = eye - SPHERE_C
    b, cc = o @ d, o @ o - SPHERE_R ** 2
    disc = b * b - cc
    if disc < 0:
        return math.inf
    t0, t1 = -b - math.sqrt(disc), -b + math.sqrt(disc)
    return t0 if t0 >= 0 else (t1 if t1 >= 0 else math.inf)


@pytest.mark.parametrize("method, composition", [("exact", "auto"), ("exact", "homogeneous"), ("exact", "tensor"),
                                                 ("frustum", "auto")])
@pytest.mark.parametrize("rootfinder", ["lr81", "mr07", "rf", "sturm"])
def test03_sphere_every_method_and_finder(method: str, composition: str, rootfinder: str) -> None:
    surface = sphere_surface()
    for eye in ((3.0, -2.5, 1.5), (0.4, -0.1, 0.3)):  # outside the box, inside the sphere
        camera = waveiso.Camera(eye=eye, target=tuple(SPHERE_C), up=(0, 0, 1), fov_y=40, width=40, height=30)
        frame = surface.render(camera, rootfinder=rootfinder, composition=composition, method=method)
        ref = np.array([[sphere_depth(np.array(eye), d) for d in row] for row in camera.directions()])
        assert np.count_nonzero(np.isinf(ref) != np.isinf(frame.depth)) <= 3
        both = np.isfinite(ref) & np.isfinite(frame.depth)
        assert both.sum() > 200
        # MR07 converges linearly from one side (roots/mr07.h): looser on grazing rays.
        tol = 2e-3 if rootfinder == "mr07" else 2e-4
        assert np.max(np.abs(frame.depth[both] - ref[both])) < tol


@pytest.mark.parametrize("name", list(EXAMPLES))
def test04_exact_and_frustum_agree(name: str) -> None:
    surface = waveiso.AlgebraicSurface.example(name)
    camera = waveiso.Camera.framing(surface, width=96, height=72, direction=EXAMPLES[name].direction)
    ours, ff = surface.render(camera), surface.render(camera, method="frustum")
    assert ours.stats["box_rays"] == ff.stats["box_rays"]
    both = ours.mask & ff.mask
    assert both.sum() > 500
    # grazing rays near silhouettes (tangential contacts) may go either way: a handful
    assert np.count_nonzero(ours.mask != ff.mask) <= both.sum() // 200
    assert np.count_nonzero(np.abs(ours.depth[both] - ff.depth[both]) > 1e-3) <= both.sum() // 200


def test05_every_finder_and_composition_draws_the_same_surface() -> None:
    surface = waveiso.AlgebraicSurface.example("fig4c")
    camera = waveiso.Camera.framing(surface, width=64, height=48)
    ref = surface.render(camera, tolerance=1e-6)
    for rootfinder in waveiso.ROOT_FINDERS:
        for composition in ("homogeneous", "tensor"):
            frame = surface.render(camera, rootfinder=rootfinder, composition=composition, tolerance=1e-6)
            both = frame.mask & ref.mask
            assert np.count_nonzero(frame.mask != ref.mask) <= both.sum() // 100, (rootfinder, composition)
            tol = 1e-2 if rootfinder == "mr07" else 1e-3
            assert np.count_nonzero(np.abs(frame.depth[both] - ref.depth[both]) > tol) <= both.sum() // 100


def test06_frame_contents() -> None:
    surface = sphere_surface()
    camera = waveiso.Camera(eye=(3, -2.5, 1.5), target=tuple(SPHERE_C), fov_y=40, width=50, height=40)
    frame = surface.render(camera)
    assert isinstance(frame, waveiso.Frame)
    assert frame.depth.shape == (40, 50) and frame.depth.dtype == np.float32
    assert frame.normal.shape == (40, 50, 3) and frame.image.shape == (40, 50, 4) and frame.image.dtype == np.uint8
    hit = frame.mask
    assert hit.any() and (~hit).any()
    assert np.all(frame.image[~hit, 3] == 0) and np.all(frame.image[hit, 3] == 255)
    assert np.all(frame.normal[~hit] == 0)
    # normals: the unit gradient of f (towards increasing f: outwards for this sphere)
    points = np.array(camera.eye) + frame.depth[hit][:, None] * camera.directions()[hit]
    outward = (points - SPHERE_C) / np.linalg.norm(points - SPHERE_C, axis=1, keepdims=True)
    assert np.min(np.sum(frame.normal[hit] * outward, axis=1)) > 0.999
    s = frame.stats
    assert s["rays"] == 2000 and s["hits"] == int(hit.sum()) and s["box_rays"] >= s["hits"]
    assert (s["method"], s["composition"], s["rootfinder"], s["degree"], s["surface_degree"]) == \
        ("exact", "homogeneous", "lr81", 2, 2)
    assert s["iterations"] == 6 * (2 + 1) and s["tolerance"] == pytest.approx(1e-6) and s["setup_ms"] >= 0
    assert s["render_ms"] > 0 and s["axis_degrees"] == (2, 2, 2) and s["backend"] == "cpu"
    assert "waveiso.Frame 50x40" in repr(frame) and frame.png()[:8] == b"\x89PNG\r\n\x1a\n"


def test07_defaults_and_stats_of_the_figure4_surfaces() -> None:
    for name, degree in (("fig4a", 3), ("fig4b", 6), ("fig4c", 9)):
        surface = waveiso.AlgebraicSurface.example(name)
        assert surface.degree == degree
        camera = waveiso.Camera.framing(surface, width=16, height=12)
        s = surface.render(camera, tolerance=0).stats  # the paper's setting
        auto = "tensor" if degree == 3 else "homogeneous"  # surface_render.h: default_composition
        assert (s["composition"], s["degree"], s["iterations"]) == (auto, degree, min(6 * (degree + 1), 64))
        assert s["tolerance"] == 0.0 and s["root_iterations"] > 0
        assert surface.render(camera, method="frustum").stats["composition"] is None
        assert surface.render(camera, composition="tensor").stats["degree"] == degree


def test08_coefficients_and_formula_give_the_same_surface() -> None:
    text = "x^2 + y^2 + z^2 - (x*y*z)^3 - x^2*y - 1"
    a = waveiso.AlgebraicSurface(text, box=((-1.5,) * 3, (1.5,) * 3))
    b = waveiso.AlgebraicSurface(a.coefficients, box=a.box)
    camera = waveiso.Camera.framing(a, width=40, height=30)
    np.testing.assert_array_equal(a.render(camera).depth, b.render(camera).depth)
    assert a.expression == text and b.expression == "-x^3*y^3*z^3 - x^2*y + x^2 + y^2 + z^2 - 1"
    assert a.evaluate([[0, 0, 0], [1, 0, 0]]).tolist() == [-1.0, 0.0]


def test09_framing_sees_the_whole_box() -> None:
    surface = waveiso.AlgebraicSurface("x + y + z - 0.5", box=((-1, -2, 0), (3, 1, 0.5)))
    camera = waveiso.Camera.framing(surface, width=64, height=48)
    eye, target = np.array(camera.eye), np.array(camera.target)
    np.testing.assert_allclose(target, [1, -0.5, 0.25])
    forward = (target - eye) / np.linalg.norm(target - eye)
    for corner in np.array(np.meshgrid(*zip(*surface.box))).T.reshape(-1, 3):
        v = (corner - eye) / np.linalg.norm(corner - eye)
        assert math.degrees(math.acos(np.clip(v @ forward, -1, 1))) < camera.fov_y / 2


def test10_threads_do_not_change_the_image() -> None:
    surface = waveiso.AlgebraicSurface.example("fig4b")
    camera = waveiso.Camera.framing(surface, width=48, height=40)
    one, three = surface.render(camera, threads=1), surface.render(camera, threads=3)
    np.testing.assert_array_equal(one.image, three.image)
    assert one.stats["threads"] == 1 and three.stats["threads"] == 3


def test10b_surfaces_can_be_pickled() -> None:
    import copy
    import pickle

    surface = waveiso.AlgebraicSurface("x^2 + y^2 + z^2 - 1 + 0.1*x*y", box=((-1.5,) * 3, (1.5,) * 3), threads=2)
    camera = waveiso.Camera.framing(surface, width=40, height=30)
    expected = surface.render(camera)
    for clone in (pickle.loads(pickle.dumps(surface)), copy.deepcopy(surface)):
        assert clone.expression == surface.expression and clone.box == surface.box
        frame = clone.render(camera)
        np.testing.assert_array_equal(frame.depth, expected.depth)
        assert frame.stats["threads"] == expected.stats["threads"] == 2


CAMERA = waveiso.Camera(eye=(4, -4, 3), target=(0, 0, 0), width=8, height=8)
ERRORS = {
    "box shape": (lambda: waveiso.AlgebraicSurface("x", box=(0, 1)), ValueError,
                  ["box", "((x0, y0, z0), (x1, y1, z1))"]),
    "box order": (lambda: waveiso.AlgebraicSurface("x", box=((0, 0, 0), (1, -1, 1))), ValueError, ["x0 < x1"]),
    "box infinite": (lambda: waveiso.AlgebraicSurface("x", box=((0, 0, 0), (1, math.inf, 1))), ValueError, ["finite"]),
    "box type": (lambda: waveiso.AlgebraicSurface("x", box="cube"), (TypeError, ValueError), ["box"]),
    "constant": (lambda: waveiso.AlgebraicSurface("2 + 3"), ValueError, ["constant", "no surface"]),
    "zero": (lambda: waveiso.AlgebraicSurface("x - x"), ValueError, ["zero", "no surface"]),
    "degree": (lambda: waveiso.AlgebraicSurface("x^7"), waveiso.PolynomialSyntaxError, ["degree 7 in x"]),
    "syntax": (lambda: waveiso.AlgebraicSurface("x +* y"), waveiso.PolynomialSyntaxError, ["column 4"]),
    "coefficients": (lambda: waveiso.AlgebraicSurface(np.ones((2, 9, 1))), ValueError, ["entries per axis"]),
    "not a polynomial": (lambda: waveiso.AlgebraicSurface(3.5), ValueError, ["3-D array"]),
    "method": (lambda: waveiso.AlgebraicSurface("x").render(CAMERA, method="ff"), ValueError,
               ["method", "'exact', 'frustum'", "'ff'"]),
    "composition": (lambda: waveiso.AlgebraicSurface("x").render(CAMERA, composition="pf"), ValueError,
                    ["composition", "'auto', 'homogeneous', 'tensor'"]),
    "rootfinder": (lambda: waveiso.AlgebraicSurface("x").render(CAMERA, rootfinder="newton"), ValueError,
                   ["rootfinder", "'lr81'"]),
    "iterations": (lambda: waveiso.AlgebraicSurface("x").render(CAMERA, iterations=65), ValueError,
                   ["iterations", "0..64", "65"]),
    "tolerance": (lambda: waveiso.AlgebraicSurface("x").render(CAMERA, tolerance=-1), ValueError, ["tolerance"]),
    "camera": (lambda: waveiso.AlgebraicSurface("x").render("camera"), TypeError, ["camera", "waveiso.Camera"]),
    "threads": (lambda: waveiso.AlgebraicSurface("x", threads=-2), ValueError, ["threads"]),
    "backend": (lambda: waveiso.AlgebraicSurface("x").render(CAMERA, backend="opencl"), ValueError,
                ["backend", "'cpu', 'cuda'", "'opencl'"]),
    "example": (lambda: waveiso.AlgebraicSurface.example("fig5"), ValueError, ["fig4a", "fig5"]),
}


@pytest.mark.parametrize("name", ERRORS)
def test11_bad_input_is_a_clear_error(name: str) -> None:
    call, error, fragments = ERRORS[name]
    with pytest.raises(error) as info:
        call()
    message = str(info.value)
    assert all(f in message for f in fragments) and "\n" not in message, message
