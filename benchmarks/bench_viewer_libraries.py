"""The viewer libraries we measured before writing our own page: rerun-sdk, viser, meshcat.

Each writes the same 10 s of a recorded run (the robot's geom poses at the replay's frame
rate, as boxes) its own way: rerun an .rrd recording, viser a serialized scene
(``get_scene_serializer``), meshcat an animation in its self-contained static HTML. Prints
per library the process CPU and wall time to write, the file size and the installed size
of its own packages. Libraries not installed are reported as such; install them into a
scratch venv (``pip install rerun-sdk viser meshcat``), never into the project's.

    python benchmarks/bench_viewer_libraries.py REPLAY_JSON LIB [LIB ...]

REPLAY_JSON is a run's replay.json (``mp-ompl experiment kick-stand --out DIR``). The
browser side (load time, frame rate in headless Chromium) is measured by serving each
library's viewer and opening it with :class:`loco.view.browser.Browser`; see the note of
issue 38 for those figures.
"""

from __future__ import annotations

import argparse
import importlib.metadata
import json
import os
import tempfile
import time
from pathlib import Path

import numpy as np

PACKAGES = {
    "rerun": ("rerun-sdk",),
    "viser": ("viser",),
    "meshcat": ("meshcat",),
}


def installed_mb(dist: str) -> float | None:
    """Size of the files a distribution installed (MB), None if it is not installed."""
    try:
        files = importlib.metadata.distribution(dist).files or []
    except importlib.metadata.PackageNotFoundError:
        return None
    total = 0
    for f in files:
        p = Path(f.locate())
        if p.is_file():
            total += p.stat().st_size
    return total / 1e6


def write_rerun(geoms, t, poses, out: Path) -> Path:
    import rerun as rr

    rr.init("replay", spawn=False)
    path = out / "replay.rrd"
    rr.save(str(path))
    for j, g in enumerate(geoms):
        rr.log(f"robot/g{j}", rr.Boxes3D(half_sizes=[g["size"]]), static=True)
    for i in range(len(t)):
        rr.set_time("sim", duration=float(t[i]))
        for j in range(len(geoms)):
            rot = poses[i, j, 3:].reshape(3, 3)
            rr.log(f"robot/g{j}", rr.Transform3D(translation=poses[i, j, :3], mat3x3=rot))
    rr.disconnect()
    return path


def write_viser(geoms, t, poses, out: Path) -> Path:
    import viser
    import viser.transforms as tf

    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    handles = [
        server.scene.add_box(f"/g{j}", dimensions=tuple(2 * np.array(g["size"])))
        for j, g in enumerate(geoms)
    ]
    rec = server.get_scene_serializer()
    dt = float(np.median(np.diff(t)))
    for i in range(len(t)):
        for j, h in enumerate(handles):
            h.position = poses[i, j, :3]
            h.wxyz = tf.SO3.from_matrix(poses[i, j, 3:].reshape(3, 3)).wxyz
        rec.insert_sleep(dt)
    path = out / "replay.viser"
    path.write_bytes(rec.serialize())
    server.stop()
    return path


def write_meshcat(geoms, t, poses, out: Path) -> Path:
    import meshcat
    import meshcat.animation as ma
    import meshcat.geometry as mg

    vis = meshcat.Visualizer()  # starts meshcat's zmq/tornado server process
    for j, g in enumerate(geoms):
        vis[f"g{j}"].set_object(mg.Box(list(2 * np.array(g["size"]))))
    fps = round(1.0 / float(np.median(np.diff(t))))
    anim = ma.Animation(default_framerate=fps)
    for i in range(len(t)):
        with anim.at_frame(vis, i) as frame:
            for j in range(len(geoms)):
                pose = np.eye(4)
                pose[:3, :3] = poses[i, j, 3:].reshape(3, 3)
                pose[:3, 3] = poses[i, j, :3]
                frame[f"g{j}"].set_transform(pose)
    vis.set_animation(anim, play=False)
    path = out / "replay-meshcat.html"
    path.write_text(vis.static_html())
    return path


WRITERS = {"rerun": write_rerun, "viser": write_viser, "meshcat": write_meshcat}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("replay", type=Path)
    ap.add_argument("libs", nargs="+", choices=sorted(WRITERS))
    ap.add_argument("--seconds", type=float, default=10.0)
    args = ap.parse_args()
    doc = json.loads(args.replay.read_text())
    t = np.array(doc["frames"]["t_s"])
    sel = np.flatnonzero(t < args.seconds)
    poses = np.array(doc["frames"]["geoms"])[sel]
    geoms = doc["scene"]["moving"]
    for lib in args.libs:
        sizes = {d: installed_mb(d) for d in PACKAGES[lib]}
        if any(v is None for v in sizes.values()):
            print(json.dumps({"lib": lib, "installed": False}))
            continue
        with tempfile.TemporaryDirectory() as tmp:
            c0, w0 = time.process_time(), time.perf_counter()
            path = WRITERS[lib](geoms, t[sel], poses, Path(tmp))
            row = {
                "lib": lib,
                "frames": int(sel.size),
                "write_cpu_s": time.process_time() - c0,
                "write_wall_s": time.perf_counter() - w0,
                "file_mb": path.stat().st_size / 1e6,
                "installed_mb": sizes,
                "loadavg": os.getloadavg()[0],
            }
        print(json.dumps(row))


if __name__ == "__main__":
    main()
