"""``evaluate``: the B-spline field of a volume and its gradient (the core's, with one-line
errors for arguments of the wrong type, see ``waveiso._conversion_errors``)."""

from __future__ import annotations

import numpy as np

from waveiso import _core
from waveiso._conversion_errors import call

__all__ = ["evaluate"]


def evaluate(volume: np.ndarray, points: np.ndarray, degree: int) -> tuple[np.ndarray, np.ndarray]:
    return call(_core.evaluate, volume=volume, points=points, degree=degree)


evaluate.__doc__ = _core.evaluate.__doc__.partition("\n\n")[2]  # the core's, less its signature line
