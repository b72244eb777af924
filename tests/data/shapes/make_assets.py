"""Regenerate the small shape test assets in this folder (run once; the files are committed).

/work/venv/bin/python tests/data/shapes/make_assets.py
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import trimesh

HERE = Path(__file__).parent


def star_d(cx: float, cy: float, r_out: float, r_in: float, points: int = 5) -> str:
    ang = np.pi / 2 + np.arange(2 * points) * np.pi / points
    r = np.where(np.arange(2 * points) % 2 == 0, r_out, r_in)
    x = cx + r * np.cos(ang)
    y = cy - r * np.sin(ang)  # SVG y down: the star's top point is at small y
    return "M " + " L ".join(f"{a:.4f} {b:.4f}" for a, b in zip(x, y, strict=True)) + " Z"


def text_d(text: str, scale: float, x0: float, y0: float) -> str:
    from matplotlib.font_manager import FontProperties
    from matplotlib.textpath import TextPath

    tp = TextPath((0, 0), text, size=1.0, prop=FontProperties(family="DejaVu Sans"))
    parts = []
    for poly in tp.to_polygons(closed_only=True):
        pts = [(x0 + scale * x, y0 - scale * y) for x, y in poly[:-1]]
        parts.append("M " + " L ".join(f"{a:.3f} {b:.3f}" for a, b in pts) + " Z")
    return " ".join(parts)


def main() -> None:
    (HERE / "star.svg").write_text(
        '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100" width="100mm" height="100mm">\n'
        f'  <path d="{star_d(50, 50, 45, 18)}" fill="#ffd000" stroke="none"/>\n</svg>\n'
    )
    # an asymmetric "L" so mirroring or flipping is detectable: tall bar on the left,
    # foot to the right at the bottom (SVG y grows downward)
    (HERE / "ell.svg").write_text(
        '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 60 100">\n'
        '  <path d="M 0 0 L 20 0 L 20 80 L 60 80 L 60 100 L 0 100 Z" fill="#00a0ff"/>\n</svg>\n'
    )
    # nested transforms, <use>, CSS class and style fills, an arc, a gradient, defs
    (HERE / "features.svg").write_text(
        """<?xml version="1.0" encoding="UTF-8"?>
<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink"
     width="200mm" height="100mm" viewBox="0 0 200 100">
  <style>.red { fill: #ff0000; stroke: none } .blue { stroke: #0000ff; fill: none; stroke-width: 2 }</style>
  <defs>
    <linearGradient id="grad"><stop offset="0" stop-color="#000000"/><stop offset="1" stop-color="#ffffff"/></linearGradient>
    <path id="tri" d="M 0 0 L 20 0 L 10 17 Z"/>
    <rect id="hidden-in-defs" x="0" y="0" width="200" height="100" fill="#123456"/>
  </defs>
  <g transform="translate(10,10)">
    <g transform="scale(2)"><rect class="red" x="0" y="0" width="10" height="10"/></g>
  </g>
  <use xlink:href="#tri" x="60" y="15" style="fill:#00ff00"/>
  <path class="blue" d="M 110 40 A 20 20 0 0 1 150 40"/>
  <circle cx="175" cy="25" r="15" fill="url(#grad)"/>
  <rect x="0" y="0" width="5" height="5" fill="#ff00ff" display="none"/>
</svg>
"""
    )
    # nested transforms only: a 10x10 square translated, rotated 90 and scaled 3
    (HERE / "nested.svg").write_text(
        """<svg xmlns="http://www.w3.org/2000/svg" viewBox="-100 -100 200 200">
  <g transform="translate(30,0)"><g transform="rotate(90)"><g transform="scale(3)">
    <rect x="0" y="0" width="10" height="5" style="fill:#ff8800"/>
  </g></g></g>
</svg>
"""
    )
    # text converted to paths, as drawing programs do ("Object to path")
    (HERE / "text_paths.svg").write_text(
        '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 300 100">\n'
        f'  <path fill="#ffffff" fill-rule="nonzero" d="{text_d("SHOW", 70, 10, 80)}"/>\n</svg>\n'
    )
    # even-odd ring: a square with a square hole from one compound path
    ring = "M 0 0 L 100 0 L 100 100 L 0 100 Z M 25 25 L 75 25 L 75 75 L 25 75 Z"
    (HERE / "evenodd.svg").write_text(
        '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">\n'
        f'  <path fill="#ff0000" fill-rule="evenodd" d="{ring}"/>\n</svg>\n'
    )
    (HERE / "nonzero.svg").write_text(
        '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">\n'
        f'  <path fill="#ff0000" fill-rule="nonzero" d="{ring}"/>\n</svg>\n'
    )
    # duplicated geometry (a filled shape and a stroked copy on top): drones must not double up
    (HERE / "duplicate.svg").write_text(
        """<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">
  <rect x="10" y="10" width="80" height="80" fill="#ff0000"/>
  <rect x="10" y="10" width="80" height="80" fill="none" stroke="#00ff00"/>
</svg>
"""
    )
    # content that is never drawn by itself: clip paths, masks, patterns, markers, and a
    # symbol (drawn once, where it is <use>d)
    (HERE / "unrendered.svg").write_text(
        """<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink"
     viewBox="0 0 100 100" fill="none">
  <clipPath id="c"><rect x="0" y="0" width="100" height="100" fill="#ff0000"/></clipPath>
  <mask id="m"><rect x="0" y="0" width="100" height="100" fill="#00ff00"/></mask>
  <symbol id="s"><rect x="0" y="0" width="10" height="10" fill="#0000ff"/></symbol>
  <pattern id="p"><rect x="0" y="0" width="10" height="10" fill="#ffff00"/></pattern>
  <marker id="mk"><rect x="0" y="0" width="10" height="10" fill="#00ffff"/></marker>
  <g clip-path="url(#c)"><circle cx="50" cy="50" r="20" fill="#ffffff"/></g>
  <use xlink:href="#s" x="70" y="70"/>
</svg>
"""
    )
    # bad inputs
    (HERE / "empty.svg").write_text(
        '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 10"><g/><rect width="5" height="5" fill="none"/></svg>\n'
    )
    (HERE / "text_only.svg").write_text(
        '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 10"><text x="1" y="5">HI</text></svg>\n'
    )
    (HERE / "bomb.svg").write_text(
        """<?xml version="1.0"?>
<!DOCTYPE svg [
  <!ENTITY a "aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa">
  <!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;">
  <!ENTITY c "&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;">
  <!ENTITY d "&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;">
  <!ENTITY e "&d;&d;&d;&d;&d;&d;&d;&d;&d;&d;">
  <!ENTITY f "&e;&e;&e;&e;&e;&e;&e;&e;&e;&e;">
  <!ENTITY g "&f;&f;&f;&f;&f;&f;&f;&f;&f;&f;">
]>
<svg xmlns="http://www.w3.org/2000/svg"><text>&g;</text><rect width="5" height="5"/></svg>
"""
    )
    (HERE / "xxe.svg").write_text(
        """<?xml version="1.0"?>
<!DOCTYPE svg [<!ENTITY secret SYSTEM "file:///etc/passwd">]>
<svg xmlns="http://www.w3.org/2000/svg"><text>&secret;</text><rect width="5" height="5"/></svg>
"""
    )
    use_bomb = [
        '<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink">'
    ]
    use_bomb.append('<defs><rect id="l0" width="1" height="1"/>')
    for k in range(1, 9):
        uses = "".join(f'<use xlink:href="#l{k - 1}"/>' for _ in range(10))
        use_bomb.append(f'<g id="l{k}">{uses}</g>')
    use_bomb.append('</defs><use xlink:href="#l8"/></svg>\n')
    (HERE / "use_bomb.svg").write_text("\n".join(use_bomb))
    (HERE / "nan.svg").write_text(
        '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 10"><path d="M 0 0 L NaN 5 L 5 5 Z" fill="#fff"/></svg>\n'
    )
    (HERE / "binary.svg").write_bytes(bytes(range(256)) * 8)

    # meshes
    sphere = trimesh.creation.icosphere(subdivisions=3, radius=1.0)
    colors = np.zeros((len(sphere.vertices), 4), dtype=np.uint8)
    colors[:, 3] = 255
    colors[sphere.vertices[:, 1] > 0, 0] = 255  # top half red (y up)
    colors[sphere.vertices[:, 1] <= 0, 2] = 255  # bottom half blue
    sphere.visual.vertex_colors = colors
    sphere.export(HERE / "ball_colors.ply")
    torus = trimesh.creation.torus(
        major_radius=1.0, minor_radius=0.35, major_sections=48, minor_sections=24
    )
    torus.export(HERE / "torus.stl")
    box = trimesh.creation.box(extents=(2.0, 1.0, 1.0))
    box.unmerge_vertices()  # so per-face colours survive as per-corner colours in GLB
    fc = np.tile(np.array([0, 255, 0, 255], dtype=np.uint8), (len(box.faces), 1))
    fc[box.face_normals[:, 0] > 0.5] = (255, 0, 255, 255)
    box.visual.face_colors = fc
    box.export(HERE / "box_faces.glb")
    box.export(HERE / "box_faces.ply")
    # a textured sheet (GLB with an image): left half red, right half blue in the texture
    from PIL import Image

    g = np.linspace(-1.0, 1.0, 21)
    xx, yy = np.meshgrid(g, g)
    verts = np.column_stack([xx.ravel(), yy.ravel(), np.zeros(xx.size)])
    idx = np.arange(xx.size).reshape(21, 21)
    a, b, c, d = (
        idx[:-1, :-1].ravel(),
        idx[:-1, 1:].ravel(),
        idx[1:, 1:].ravel(),
        idx[1:, :-1].ravel(),
    )
    faces = np.vstack([np.column_stack([a, b, c]), np.column_stack([a, c, d])])
    image = Image.new("RGB", (64, 8))
    image.paste((255, 0, 0), (0, 0, 32, 8))
    image.paste((0, 0, 255), (32, 0, 64, 8))
    uv = (verts[:, :2] + 1.0) / 2.0
    sheet = trimesh.Trimesh(verts, faces, process=False)
    sheet.visual = trimesh.visual.TextureVisuals(uv=uv, image=image)
    sheet.export(HERE / "textured.glb")
    cone = trimesh.creation.cone(radius=1.0, height=2.0, sections=48)
    cone.export(HERE / "cone.off")
    cone.export(HERE / "cone.obj")
    open_mesh = trimesh.creation.icosphere(subdivisions=2)
    keep = open_mesh.triangles_center[:, 2] < 0.5  # cut a hole in the top
    open_mesh = trimesh.Trimesh(open_mesh.vertices, open_mesh.faces[keep])
    open_mesh.export(HERE / "open_bowl.stl")
    (HERE / "points_only.ply").write_text(
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
        "property float z\nend_header\n0 0 0\n1 0 0\n0 1 0\n"
    )
    (HERE / "nan.obj").write_text(
        "v 0 0 0\nv 1 0 0\nv nan 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 2 3 4\nf 1 3 4\n"
    )


if __name__ == "__main__":
    main()
