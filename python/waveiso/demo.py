"""The built-in example (``waveiso demo``): two generated volumes rendered to PNG, timed.

    bucky            C60 density (waveiso.volumes.buckyball: 60 Gaussians at the vertices of a
                     truncated icosahedron), 64^3 float32, at iso 0.3: the cage of atoms and bonds
    marschner-lobb   the Marschner-Lobb test signal (f_m 6, alpha 0.25), 41^3, at iso 0.5

Both are generated in numpy (no files needed) and rendered tri-cubic with the exact method (SB2 +
LR81) on every core, from the default view direction (waveiso.Camera.framing) at a distance that
fits the object. Images go to waveiso-demo-<name>.png in the output folder.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from waveiso.render import Camera, Renderer, Volume
from waveiso.volumes import BUCKYBALL_ISO, MARSCHNER_LOBB_ISO, buckyball, marschner_lobb

__all__ = ["BACKGROUND", "SCENES", "DemoResult", "Scene", "run_demo"]

# Dark grey behind the surfaces (the frames themselves are transparent where rays miss).
BACKGROUND = (0.10, 0.10, 0.12)


@dataclass(frozen=True)
class Scene:
    name: str
    title: str
    make: Callable[[], np.ndarray]
    iso: float
    radius: float  # of the sphere around the volume's centre that the view fits, in voxels


SCENES = (
    Scene("bucky", "C60 buckyball density, 64^3", lambda: buckyball(64), BUCKYBALL_ISO, 30.0),
    Scene("marschner-lobb", "Marschner-Lobb, 41^3", lambda: marschner_lobb(41), MARSCHNER_LOBB_ISO, 24.0),
)


@dataclass(frozen=True)
class DemoResult:
    scene: Scene
    path: Path
    generate_ms: float
    stats: dict

    def line(self) -> str:
        s = self.stats
        return (f"{self.scene.name}: {self.scene.title}, iso {self.scene.iso:g}, degree {s['degree']}: "
                f"rendered {s['width']}x{s['height']} in {s['render_ms']:.1f} ms ({s['hits']} hits, "
                f"{s['threads']} thread{'' if s['threads'] == 1 else 's'}; octree {s['octree_build_ms']:.1f} ms) "
                f"-> {self.path}")


def run_demo(out_dir: Path, width: int, height: int, degree: int = 3, threads: int = 0,
             report: Callable[[DemoResult], None] | None = None) -> list[DemoResult]:
    """Render every scene into out_dir (created if missing); returns one result per scene and
    calls `report` with each as soon as it is written."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    results = []
    for scene in SCENES:
        start = time.perf_counter()
        volume = Volume(scene.make())
        generate_ms = (time.perf_counter() - start) * 1e3
        camera = Camera.framing(volume, width=width, height=height, radius=scene.radius)
        frame = Renderer(volume, degree, threads=threads).render(camera, iso=scene.iso)
        path = frame.save(out_dir / f"waveiso-demo-{scene.name}.png", background=BACKGROUND)
        result = DemoResult(scene, path, generate_ms, frame.stats)
        if report is not None:
            report(result)
        results.append(result)
    return results
