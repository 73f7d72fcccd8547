"""The peer: a straightforward pyrender + Pillow loop drawing the reference configuration's
four monkeys (the Sun and three planets, placed where the report's shaders put them on screen)
at the same size, one PNG per frame. Run by bench/vs_pyrender.py under a Python that has
pyrender (``pip install pyrender``); it prints one line: ``frames/s <value>``.

    PYOPENGL_PLATFORM=egl python bench/pyrender_loop.py OUTDIR --frames 120 --size 1024x768
"""
from __future__ import annotations

import argparse
import math
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("PYOPENGL_PLATFORM", "egl")

import numpy as np  # noqa: E402
import pyrender  # noqa: E402
import trimesh  # noqa: E402
from PIL import Image  # noqa: E402

SUZANNE = Path(__file__).resolve().parent.parent / "monkey_render" / "assets" / "suzanne.obj"


def rotation_y(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    m = np.eye(4)
    m[0, 0], m[0, 2], m[2, 0], m[2, 2] = c, s, -s, c
    return m


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("outdir", type=Path)
    parser.add_argument("--frames", type=int, default=120)
    parser.add_argument("--size", default="1024x768")
    args = parser.parse_args()
    w, h = (int(v) for v in args.size.lower().split("x"))
    args.outdir.mkdir(parents=True, exist_ok=True)

    mesh = trimesh.load(SUZANNE, force="mesh")
    sun_material = pyrender.MetallicRoughnessMaterial(baseColorFactor=(1.0, 0.6, 0.1, 1.0),
                                                      emissiveFactor=(1.0, 0.5, 0.1))
    planet_material = pyrender.MetallicRoughnessMaterial(baseColorFactor=(0.8, 0.4, 0.4, 1.0))
    scene = pyrender.Scene(bg_color=(0, 0, 0, 0), ambient_light=(0.2, 0.1, 0.1))
    sun = scene.add(pyrender.Mesh.from_trimesh(mesh, material=sun_material))
    planets = [scene.add(pyrender.Mesh.from_trimesh(mesh, material=planet_material))
               for _ in range(3)]
    light = scene.add(pyrender.PointLight(color=(1.0, 0.8, 0.6), intensity=30.0))
    camera = pyrender.PerspectiveCamera(yfov=math.radians(50.7046), znear=0.01, zfar=1000.0,
                                        aspectRatio=w / h)
    # pyrender's camera looks down -Z: turn it round to look down +Z from (0, 0, -5).
    pose = rotation_y(math.pi)
    pose[:3, 3] = (0.0, 0.0, -5.0)
    scene.add(camera, pose=pose)
    renderer = pyrender.OffscreenRenderer(w, h)

    def place(k: int) -> None:
        c = 1.0 + 0.02 * k
        sun_pose = rotation_y(c) @ np.diag([0.6, 0.6, 0.6, 1.0])
        sun_pose[:3, 3] = (0.0, 0.5 * math.sin(c), 5.0)
        scene.set_pose(sun, sun_pose)
        scene.set_pose(light, sun_pose)
        for i, node in enumerate(planets, start=1):
            # The report's planets sit i orbit steps from the Sun on screen, turning both ways.
            angle = (-c if i % 2 else c) - math.radians(45.0) * ((i - 1) // 2)
            pose = sun_pose.copy()
            pose[:3, 3] += 1.2 * i * np.array([math.cos(angle), math.sin(angle), 0.0])
            scene.set_pose(node, pose)

    place(0)
    renderer.render(scene)  # warm-up
    t0 = time.perf_counter()
    for k in range(args.frames):
        place(k)
        color, _ = renderer.render(scene)
        Image.fromarray(color).save(args.outdir / f"frame_{k:04d}.png")
    fps = args.frames / (time.perf_counter() - t0)
    renderer.delete()
    print(f"frames/s {fps:.2f}")
    sys.stdout.flush()


if __name__ == "__main__":
    main()
