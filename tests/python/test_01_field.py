"""evaluate(): the B-spline field equals scipy's map_coordinates (DESIGN §1), and its gradient
equals finite differences of scipy's field.

The volume has an anisotropic shape (nx != ny != nz) so that any axis-order mistake shows.
Points include the box faces, the sample planes (cell boundaries of odd degrees), the
half-integer planes (cell boundaries of even degrees) and the corners of both grids.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import ANISOTROPIC_SHAPE, extents, random_points, random_volume, scipy_field, special_points

import waveiso

DEGREES = (1, 2, 3)

# Values: evaluate and scipy both form a convex combination of coefficients (B-spline weights are
# non-negative and sum to 1), each with a few roundings per weight; 1e-12 x max|c| is ~4500 ulps.
VALUE_RTOL = 1e-12


@pytest.mark.parametrize("degree", DEGREES)
def test01_values_match_scipy(degree: int) -> None:
    seed = 100 + degree
    rng = np.random.default_rng(seed)
    volume = random_volume(seed)
    points = np.concatenate([random_points(rng, volume.shape, 5000), special_points(rng, volume.shape)])
    values, gradients = waveiso.evaluate(volume, points, degree)
    assert values.shape == (len(points),) and gradients.shape == (len(points), 3)
    assert values.dtype == np.float64 and gradients.dtype == np.float64
    err = np.abs(values - scipy_field(volume, points, degree))
    worst = int(np.argmax(err))
    assert err[worst] <= VALUE_RTOL * np.abs(volume).max(), \
        f"seed={seed} degree={degree}: |evaluate - scipy| = {err[worst]:.3g} at point {points[worst]}"


@pytest.mark.parametrize("shape", [(1, 1, 1), (1, 2, 3), (3, 1, 2), (2, 3, 1)])
@pytest.mark.parametrize("degree", DEGREES)
def test02_values_on_thin_volumes(shape: tuple[int, int, int], degree: int) -> None:
    """Extents of 1 or 2 samples along an axis: every coefficient read is clamped."""
    seed = 200 + degree
    rng = np.random.default_rng(seed)
    volume = random_volume(seed, shape)
    points = np.concatenate([random_points(rng, shape, 200), special_points(rng, shape, 50)])
    values, _ = waveiso.evaluate(volume, points, degree)
    np.testing.assert_allclose(values, scipy_field(volume, points, degree), rtol=0, atol=VALUE_RTOL,
                               err_msg=f"seed={seed} shape={shape} degree={degree}")


def central_difference(volume: np.ndarray, points: np.ndarray, degree: int, h: float) -> np.ndarray:
    grad = np.empty_like(points)
    for a in range(3):
        step = np.zeros(3)
        step[a] = h
        grad[:, a] = (scipy_field(volume, points + step, degree) - scipy_field(volume, points - step, degree)) / (2 * h)
    return grad


def distance_to_cell_planes(points: np.ndarray, degree: int) -> np.ndarray:
    """Per point, the distance to the nearest cell boundary plane along any axis."""
    shifted = points + (0.5 if degree % 2 == 0 else 0.0)
    return np.abs(shifted - np.round(shifted)).min(axis=1)


@pytest.mark.parametrize("degree", DEGREES)
def test03_gradient_matches_central_differences_inside_cells(degree: int) -> None:
    # h = 1e-5: rounding error ~eps/h = 2e-11; truncation h^2/6 |f'''| <= 1.4e-10 max|c| (the
    # cubic B-spline's third derivatives have absolute sum <= 8). Points within 2h of a cell
    # boundary are left out: there f' (degree 1) or f'' (degree 2) jumps; test04 covers them.
    seed = 300 + degree
    rng = np.random.default_rng(seed)
    volume = random_volume(seed)
    h = 1e-5
    points = random_points(rng, volume.shape, 4000)
    points = points[distance_to_cell_planes(points, degree) > 2 * h]
    _, gradients = waveiso.evaluate(volume, points, degree)
    expected = central_difference(volume, points, degree, h)
    np.testing.assert_allclose(gradients, expected, rtol=0, atol=1e-9 * np.abs(volume).max(),
                               err_msg=f"seed={seed} degree={degree}")


@pytest.mark.parametrize("degree", [2, 3])
def test04_gradient_continuous_across_cell_boundaries(degree: int) -> None:
    # Degrees 2 and 3 are C1, so the gradient on faces and cell boundaries is well defined; the
    # central difference straddles the jump of f'' (degree 2): error <= h |jump f''| / 2 with
    # |jump| <= 4 max|c|, so h = 1e-7 gives 2e-7; rounding eps/h adds 2e-9.
    seed = 400 + degree
    rng = np.random.default_rng(seed)
    volume = random_volume(seed)
    points = special_points(rng, volume.shape)
    _, gradients = waveiso.evaluate(volume, points, degree)
    expected = central_difference(volume, points, degree, 1e-7)
    np.testing.assert_allclose(gradients, expected, rtol=0, atol=1e-6 * np.abs(volume).max(),
                               err_msg=f"seed={seed} degree={degree}")


def test05_linear_gradient_on_sample_planes_is_one_sided() -> None:
    """Degree 1: on a sample plane the gradient jumps; evaluate returns that of the cell above,
    and on the upper face that of the last cell inside (evaluate's documented rule). Along one
    axis the tri-linear field is linear within a cell, so one-sided differences are exact up to
    rounding."""
    seed = 500
    rng = np.random.default_rng(seed)
    volume = random_volume(seed)
    hi = extents(volume.shape)
    points = special_points(rng, volume.shape)
    _, gradients = waveiso.evaluate(volume, points, 1)
    h = 1e-3
    for a in range(3):
        step = np.zeros(3)
        step[a] = h
        upper_face = points[:, a] == hi[a]
        # Only points whose step stays in one cell along axis a (on a plane, or h below the next).
        frac = points[:, a] - np.floor(points[:, a])
        keep = upper_face | (frac == 0) | (frac < 1 - 2 * h)
        p = points[keep]
        forward = (scipy_field(volume, np.minimum(p + step, hi), 1) - scipy_field(volume, p, 1)) / h
        backward = (scipy_field(volume, p, 1) - scipy_field(volume, p - step, 1)) / h
        expected = np.where(upper_face[keep], backward, forward)
        np.testing.assert_allclose(gradients[keep, a], expected, rtol=0, atol=1e-11,
                                   err_msg=f"seed={seed} axis={a}")


@pytest.mark.parametrize("degree", DEGREES)
def test06_float32_volume_is_read_exactly(degree: int) -> None:
    """A float32 volume is read as is and evaluated in float64: the same as its float64 copy."""
    seed = 600 + degree
    volume = random_volume(seed).astype(np.float32)
    points = random_points(np.random.default_rng(seed), volume.shape, 500)
    got = waveiso.evaluate(volume, points, degree)
    want = waveiso.evaluate(volume.astype(np.float64), points, degree)
    for g, w in zip(got, want, strict=True):
        np.testing.assert_array_equal(g, w, err_msg=f"seed={seed}")


def test07_strided_and_converted_inputs_give_the_same_field() -> None:
    """Views with negative or non-unit strides, Fortran order and float32 points are converted
    once (or read in place) and give bit-identical results to C-contiguous float64 copies."""
    seed = 700
    rng = np.random.default_rng(seed)
    base = random_volume(seed, (9, 12, 16))
    views = [base[::-1], base[:, ::2, 1::3], np.asfortranarray(base), base.transpose(2, 1, 0)]
    for volume in views:
        points = random_points(rng, volume.shape, 300).astype(np.float32)
        for degree in DEGREES:
            got = waveiso.evaluate(volume, np.asfortranarray(points), degree)
            want = waveiso.evaluate(np.ascontiguousarray(volume), points.astype(np.float64), degree)
            for g, w in zip(got, want, strict=True):
                np.testing.assert_array_equal(g, w, err_msg=f"seed={seed} strides={volume.strides}")


def test08_empty_point_set() -> None:
    values, gradients = waveiso.evaluate(random_volume(800), np.zeros((0, 3)), 3)
    assert values.shape == (0,) and gradients.shape == (0, 3)


@pytest.mark.parametrize("degree", DEGREES)
def test09_axis_order_without_scipy(degree: int) -> None:
    """The axis convention itself, independent of scipy_field (whose (z, y, x) reordering the
    other tests share with evaluate, so a mistake made in both would pass them): point (x, y, z)
    reads sample [z, y, x]. Samples of a linear function a x + b y + c z with a, b, c all
    different, on the anisotropic shape: uniform B-splines of every degree reproduce linear
    functions exactly away from the clamped faces (one cell in), so the value must be that
    function and the gradient (a, b, c); any axis swap or wrong extent shows."""
    assert len(set(ANISOTROPIC_SHAPE)) == 3  # precondition: a swap of two axes changes the shape
    nz, ny, nx = ANISOTROPIC_SHAPE
    a, b, c = 1.0, -7.0, 50.0
    z, y, x = np.meshgrid(np.arange(nz), np.arange(ny), np.arange(nx), indexing="ij")
    volume = a * x + b * y + c * z
    rng = np.random.default_rng(900 + degree)
    hi = extents(ANISOTROPIC_SHAPE)
    points = np.concatenate([1.0 + rng.uniform(size=(500, 3)) * (hi - 2.0),
                             [[1.0, 1.0, 1.0], [hi[0] - 1.0, hi[1] - 1.0, hi[2] - 1.0], [hi[0] - 1.0, 1.0, 1.0]]])
    values, gradients = waveiso.evaluate(volume, points, degree)
    np.testing.assert_allclose(values, points @ np.array([a, b, c]), rtol=0, atol=1e-11,
                               err_msg=f"seed={900 + degree} degree={degree}")
    np.testing.assert_allclose(gradients, np.broadcast_to([a, b, c], gradients.shape), rtol=0, atol=1e-11,
                               err_msg=f"seed={900 + degree} degree={degree}")
