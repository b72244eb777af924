"""Regenerate the assets of the bundled shows (shows/logo.svg, shows/rocket.glb).

/work/venv/bin/python tests/data/shapes/make_show_assets.py
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import trimesh

SHOWS = Path(__file__).resolve().parents[3] / "shows"


def circle_d(cx: float, cy: float, r: float) -> str:
    return f"M {cx - r} {cy} A {r} {r} 0 1 0 {cx + r} {cy} A {r} {r} 0 1 0 {cx - r} {cy} Z"


def star_d(cx: float, cy: float, r_out: float, r_in: float, points: int = 5) -> str:
    ang = np.pi / 2 + np.arange(2 * points) * np.pi / points
    r = np.where(np.arange(2 * points) % 2 == 0, r_out, r_in)
    x, y = cx + r * np.cos(ang), cy - r * np.sin(ang)
    return "M " + " L ".join(f"{a:.3f} {b:.3f}" for a, b in zip(x, y, strict=True)) + " Z"


def logo() -> str:
    # an Inkscape-like file: a layer group with a transform, CSS classes, a compound
    # even-odd ring made of arcs, and a star reused through <use>
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink"
     width="120mm" height="120mm" viewBox="0 0 120 120">
  <title>showc logo: a blue ring around a gold star</title>
  <style>
    .ring {{ fill: #1e64ff; fill-rule: evenodd; stroke: none }}
    .star {{ fill: #ffc814 }}
  </style>
  <defs>
    <path id="star" d="{star_d(0, 0, 34, 14)}"/>
  </defs>
  <g id="layer1" transform="translate(10 10)">
    <path class="ring" d="{circle_d(50, 50, 48)} {circle_d(50, 50, 40)}"/>
    <use xlink:href="#star" class="star" transform="translate(50 52)"/>
  </g>
</svg>
"""


def rocket() -> trimesh.Trimesh:
    """A y-up rocket (glTF convention): body, nose cone and three fins, coloured per part."""
    import manifold3d  # noqa: F401  (trimesh's boolean engine)

    body = trimesh.creation.cylinder(radius=1.0, height=6.0, sections=48)
    nose = trimesh.creation.cone(radius=1.0, height=2.5, sections=48)
    nose.apply_translation([0, 0, 3.0])
    fins = []
    for k in range(3):
        fin = trimesh.creation.box(extents=[1.6, 0.5, 2.0])
        fin.apply_translation([1.6, 0, -2.4])
        fin.apply_transform(trimesh.transformations.rotation_matrix(2 * np.pi * k / 3, [0, 0, 1]))
        fins.append(fin)
    parts = [(body, (235, 235, 235)), (nose, (255, 40, 20)), *[(f, (20, 90, 255)) for f in fins]]
    whole = trimesh.boolean.union([p for p, _ in parts], engine="manifold")
    whole.apply_transform(
        trimesh.transformations.rotation_matrix(-np.pi / 2, [1, 0, 0])
    )  # z-up -> y-up
    # colour each face by the part it came from (nose above, fins at the bottom outside)
    c = whole.triangles_center
    radial = np.hypot(c[:, 0], c[:, 2])
    colors = np.tile(np.array([235, 235, 235, 255], dtype=np.uint8), (len(c), 1))
    colors[c[:, 1] > 3.0 + 1e-6] = (255, 40, 20, 255)
    colors[(radial > 1.0 + 1e-6) & (c[:, 1] < -1.3)] = (20, 90, 255, 255)
    whole.unmerge_vertices()
    whole.visual.face_colors = colors[np.arange(len(whole.faces))]
    return whole


def main() -> None:
    SHOWS.mkdir(exist_ok=True)
    (SHOWS / "logo.svg").write_text(logo())
    m = rocket()
    m.export(SHOWS / "rocket.glb")


if __name__ == "__main__":
    main()
