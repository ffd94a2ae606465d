#!/usr/bin/env python3
"""What the interactive viewer costs beyond rendering, and what a drag feels like.

For each volume, a waveiso.viewer.Viewer serves in this process and an aiohttp websocket client
plays the page:

  still frames   full-size requests one at a time: the round trip (request sent -> frame
                 received) split into render_ms (the core), encode_ms (JPEG) and the rest
                 (websocket, JSON, thread hand-over, client decode of the header)
  drag           preview requests at 60 per second for a few seconds, the eye turning 1 degree
                 per request, as a mouse drag sends them: frames received per second, requests
                 dropped as stale, the preview size the server chose, and the latency from a
                 rendered request's sending to its frame's arrival

Volumes: the shared Bucky (32^3) and Engine (256x256x128) where --data (default
$WAVEISO_SHARED_DATA, else ../shared/data) has them, else a generated C60 density (64^3). Frame size 960x640 (a typical
page). Prints Markdown tables; writes bench/results/viewer.json. Timings are medians.

usage: python bench/viewer_bench.py [--quick] [--json PATH] [--data DIR]
"""

from __future__ import annotations

import argparse
import asyncio
import json
import math
import os
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np

import waveiso
from waveiso.image import write_files
from waveiso.viewer import Viewer
from waveiso.viewer.frames import unpack
from waveiso.volumes import BUCKYBALL_ISO, buckyball

ROOT = Path(__file__).resolve().parents[1]
SIZE = (960, 640)
DRAG_RATE = 60.0  # requests per second, as a browser sends them (one per display refresh)


def volumes(data: Path) -> list[tuple[str, object, float]]:
    found = []
    for name, iso in (("bucky_32x32x32_uint8.raw", 51.0), ("engine_256x256x128_uint8.raw.gz", 180.0)):
        if (data / name).is_file():
            found.append((name, waveiso.read_file(data / name), iso))
    return found or [("generated C60 64^3", buckyball(64).astype(np.float32), BUCKYBALL_ISO)]


def request(viewer: Viewer, seq: int, preview: bool, azimuth_deg: float) -> str:
    c = viewer.app.camera
    target, offset = np.array(c.target), np.array(c.eye) - c.target
    a = math.radians(azimuth_deg)
    rotated = np.array([offset[0] * math.cos(a) - offset[1] * math.sin(a),
                        offset[0] * math.sin(a) + offset[1] * math.cos(a), offset[2]])  # about z (the up)
    return json.dumps({"seq": seq, "preview": preview, "width": SIZE[0], "height": SIZE[1], "iso": viewer.app.iso,
                       "camera": {"eye": list(target + rotated), "target": list(c.target), "up": list(c.up),
                                  "fov_y": c.fov_y}, "params": {}})


async def measure(viewer: Viewer, stills: int, drag_s: float) -> dict:
    import aiohttp

    async with aiohttp.ClientSession() as session:
        async with session.ws_connect(viewer.url + "api/ws", max_msg_size=0) as ws:
            seq = 0
            still = []
            for k in range(stills + 1):  # the first one warms up (octree, JPEG encoder)
                seq += 1
                start = time.perf_counter()
                await ws.send_str(request(viewer, seq, False, 0.0))
                header, _ = unpack((await ws.receive()).data)
                if k:
                    still.append(((time.perf_counter() - start) * 1e3, header["stats"]["render_ms"],
                                  header["encode_ms"]))
            sent: dict[int, float] = {}
            frames = []

            async def receive() -> None:
                while True:
                    header, _ = unpack((await ws.receive()).data)
                    frames.append((header, time.perf_counter()))
                    if header["seq"] == seq_last:
                        return

            first = seq + 1
            seq_last = first + int(drag_s * DRAG_RATE) - 1
            receiver = asyncio.create_task(receive())
            start = time.perf_counter()
            for seq in range(first, seq_last + 1):
                sent[seq] = time.perf_counter()
                await ws.send_str(request(viewer, seq, True, seq - first + 1))
                await asyncio.sleep(max(0.0, start + (seq - first + 1) / DRAG_RATE - time.perf_counter()))
            await receiver
            elapsed = frames[-1][1] - start
    round_trip, render, encode = (statistics.median(x) for x in zip(*still))
    previews = [h for h, _ in frames]
    return {
        "still": {"frames": len(still), "round_trip_ms": round_trip, "render_ms": render, "encode_ms": encode,
                  "other_ms": round_trip - render - encode},
        "drag": {"requests": seq_last - first + 1, "frames": len(frames), "seconds": elapsed,
                 "frames_per_s": len(frames) / elapsed, "dropped": sum(h["dropped"] for h in previews),
                 "preview_size": f"{previews[-1]['width']}x{previews[-1]['height']}",
                 "preview_render_ms": statistics.median(h["stats"]["render_ms"] for h in previews),
                 "latency_ms": statistics.median((t - sent[h["seq"]]) * 1e3 for h, t in frames)},
    }


def print_table(title: str, header: list[str], rows: list[list[str]]) -> None:
    """A Markdown table under its title: the first column left-aligned, the numbers right-aligned."""
    print(f"{title}\n")
    print("| " + " | ".join(header) + " |")
    print("|---|" + "---:|" * (len(header) - 1))
    for row in rows:
        print("| " + " | ".join(row) + " |")


def main() -> int:
    parser = argparse.ArgumentParser(description="The viewer's overhead and drag frame rate.")
    parser.add_argument("--quick", action="store_true", help="a smoke run: 2 still frames, a 1 s drag")
    parser.add_argument("--json", type=Path, default=ROOT / "bench" / "results" / "viewer.json")
    parser.add_argument("--data", type=Path, default=Path(os.environ.get("WAVEISO_SHARED_DATA",
                                                                         ROOT.parent / "shared" / "data")),
                        help="folder of the shared volumes (default $WAVEISO_SHARED_DATA, else ../shared/data)")
    args = parser.parse_args()
    stills, drag_s = (2, 1.0) if args.quick else (10, 4.0)
    results = []
    for name, volume, iso in volumes(args.data):
        with Viewer(volume, iso=iso, name=name) as viewer:
            viewer.renderer.build()
            result = asyncio.run(measure(viewer, stills, drag_s))
            drag = result["drag"]
            if drag["frames"] + drag["dropped"] != drag["requests"]:  # the benchmark checks its own run
                raise SystemExit(f"viewer_bench: {drag['requests']} requests, but {drag['frames']} frames and "
                                 f"{drag['dropped']} dropped")
            results.append({"volume": name, "iso": iso, **result})
    still_rows, drag_rows = [], []
    for r in results:
        s, d = r["still"], r["drag"]
        still_rows.append([r["volume"], *(f"{s[k]:.1f}" for k in ("round_trip_ms", "render_ms", "encode_ms",
                                                                    "other_ms"))])
        drag_rows.append([r["volume"], f"{d['frames_per_s']:.1f}", f"{d['dropped']} / {d['requests']}",
                          d["preview_size"], f"{d['preview_render_ms']:.1f}", f"{d['latency_ms']:.1f}"])
    size = f"{SIZE[0]}x{SIZE[1]}"
    print_table(f"## Viewer: still frames at {size} (medians, ms)",
                ["volume", "round trip", "render", "JPEG encode", "rest (websocket, JSON, threads)"], still_rows)
    print()
    print_table(f"## Viewer: a drag, {DRAG_RATE:g} preview requests per second of {size}",
                ["volume", "frames/s", "dropped / requests", "preview size", "preview render (ms)", "latency (ms)"],
                drag_rows)
    threads = waveiso.Renderer(waveiso.Volume(np.zeros((2, 2, 2), np.float32))).threads
    report = {"benchmark": "viewer", "quick": args.quick, "size": list(SIZE), "drag_rate_per_s": DRAG_RATE,
              "machine": {"cpus": os.cpu_count(), "render_threads": threads, "platform": platform.platform(),
                          "python": sys.version.split()[0], "waveiso": waveiso.__version__},
              "results": results}
    args.json.parent.mkdir(parents=True, exist_ok=True)
    write_files({args.json: (json.dumps(report, indent=2) + "\n").encode()})
    print(f"\nwrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
