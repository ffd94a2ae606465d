"""A frame request from the viewer page, checked: a JSON object

    {"seq": 12, "preview": true, "width": 960, "height": 640, "iso": 51.0,
     "camera": {"eye": [x, y, z], "target": [x, y, z], "up": [x, y, z], "fov_y": 30},
     "params": {"degree": 3, "method": "exact", ...}}

where width x height is the full frame size (a preview is rendered smaller, see preview.py) and
params sets the render keywords of the controls (controls.py); a control left out keeps its
initial value, and an optional one (the LOD slider) may be null: off. Anything else is a
ValueError whose one-line message names the field.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from typing import Any

from waveiso.render import Camera

__all__ = ["FrameRequest", "parse_request"]


@dataclass(frozen=True)
class FrameRequest:
    seq: int
    camera: Camera  # at the full size
    iso: float
    params: dict[str, Any]
    preview: bool


def _number(name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value):
        raise ValueError(f"{name}: expected a finite number, got {value!r}")
    return float(value)


def _integer(name: str, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise ValueError(f"{name}: expected an integer, got {value!r}")
    return value


def _param(control: dict, value: Any) -> Any:
    name = control["name"]
    if control["kind"] == "select":
        values = [option["value"] for option in control["options"]]
        if not any(type(value) is type(v) and value == v for v in values):  # 3.0 or True is not degree 3
            raise ValueError(f"params.{name}: expected one of {', '.join(map(repr, values))}, got {value!r}")
        return value
    if value is None and control.get("optional"):
        return None
    number = _number(f"params.{name}", value)
    if not control["min"] <= number <= control["max"]:
        raise ValueError(f"params.{name}: expected a number in [{control['min']:g}, {control['max']:g}], got {number:g}")
    return number


def parse_request(message: Any, controls: list[dict]) -> FrameRequest:
    """The request in `message` (a decoded JSON object), checked against the controls."""
    if not isinstance(message, dict):
        raise ValueError(f"request: expected a JSON object, got {type(message).__name__}")
    camera = message.get("camera")
    if not isinstance(camera, dict):
        raise ValueError("camera: expected an object with eye, target, up and fov_y")
    try:
        full = Camera(eye=camera.get("eye"), target=camera.get("target"), up=camera.get("up"),
                      fov_y=camera.get("fov_y"), width=message.get("width"), height=message.get("height"))
    except TypeError as e:
        raise ValueError(str(e)) from None
    by_name = {c["name"]: c for c in controls}
    given = message.get("params", {})
    if not isinstance(given, dict):
        raise ValueError("params: expected an object")
    unknown = sorted(set(given) - set(by_name))
    if unknown:
        raise ValueError(f"params: unknown parameter {unknown[0]!r} (known: {', '.join(by_name)})")
    params = {name: _param(c, given[name]) if name in given else c["value"] for name, c in by_name.items()}
    preview = message.get("preview", False)
    if not isinstance(preview, bool):
        raise ValueError(f"preview: expected true or false, got {preview!r}")
    return FrameRequest(seq=_integer("seq", message.get("seq")), camera=full, iso=_number("iso", message.get("iso")),
                        params=params, preview=preview)
