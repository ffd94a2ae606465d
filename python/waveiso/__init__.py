"""waveiso: wavelet-based multiresolution isosurface rendering (Steinberger & Grabner).

This stage provides the algebraic core: the B-spline field of a volume (``evaluate``), the
composition of a cell's polynomial with a ray segment (``compose``), the four first-root finders
(``first_root``) and both in one timed loop (``solve_cells``). Volumes are numpy arrays of shape
(nz, ny, nx), x fastest; points are (x, y, z) in index space.

Modules beside the compiled core: ``waveiso.cells`` (cell lookup and coefficient gathering in
numpy), ``waveiso.volumes`` (synthetic volumes), ``waveiso.raw`` (raw volume files),
``waveiso.demo`` and ``waveiso.cli`` (the ``waveiso`` command).
"""

from waveiso._core import (
    COMPOSITIONS,
    DEGREES,
    HIT,
    INVALID,
    MAX_ITERATIONS,
    MISS,
    ROOT_FINDERS,
    __version__,
    build_info,
    compose,
    evaluate,
    first_root,
    solve_cells,
)

__all__ = [
    "COMPOSITIONS",
    "DEGREES",
    "HIT",
    "INVALID",
    "MAX_ITERATIONS",
    "MISS",
    "ROOT_FINDERS",
    "__version__",
    "build_info",
    "compose",
    "evaluate",
    "first_root",
    "solve_cells",
]
