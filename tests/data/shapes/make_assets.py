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


# A regular octahedron (closed, 8 faces, outward winding): vertices +-x, +-y, +-z.
OCTA_V = [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)]
OCTA_F = [(0, 2, 4), (2, 1, 4), (1, 3, 4), (3, 0, 4), (2, 0, 5), (1, 2, 5), (3, 1, 5), (0, 3, 5)]


def make_3mf_dae() -> None:
    """octa.3mf and octa.dae, written by hand (not by trimesh's exporters) so that loading
    them tests trimesh's readers and their dependencies (lxml, networkx, pycollada)."""
    import zipfile

    verts = "".join(f'<vertex x="{x}" y="{y}" z="{z}"/>' for x, y, z in OCTA_V)
    tris = "".join(f'<triangle v1="{a}" v2="{b}" v3="{c}"/>' for a, b, c in OCTA_F)
    model = (
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        '<model unit="millimeter" xmlns="http://schemas.microsoft.com/3dmanufacturing/core/2015/02">'
        f'<resources><object id="1" type="model"><mesh><vertices>{verts}</vertices>'
        f"<triangles>{tris}</triangles></mesh></object></resources>"
        '<build><item objectid="1"/></build></model>\n'
    )
    rels = (
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        '<Relationships xmlns="http://schemas.openxmlformats.org/package/2006/relationships">'
        '<Relationship Target="/3D/3dmodel.model" Id="rel0" '
        'Type="http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel"/></Relationships>\n'
    )
    types = (
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        '<Types xmlns="http://schemas.openxmlformats.org/package/2006/content-types">'
        '<Default Extension="rels" ContentType="application/vnd.openxmlformats-package.relationships+xml"/>'
        '<Default Extension="model" ContentType="application/vnd.ms-package.3dmanufacturing-3dmodel+xml"/>'
        "</Types>\n"
    )
    with zipfile.ZipFile(HERE / "octa.3mf", "w", zipfile.ZIP_DEFLATED) as zf:
        for name, text in (
            ("[Content_Types].xml", types),
            ("_rels/.rels", rels),
            ("3D/3dmodel.model", model),
        ):
            zf.writestr(zipfile.ZipInfo(name, date_time=(2024, 1, 1, 0, 0, 0)), text)

    floats = " ".join(f"{c}" for v in OCTA_V for c in v)
    idx = " ".join(str(i) for f in OCTA_F for i in f)
    (HERE / "octa.dae").write_text(
        '<?xml version="1.0" encoding="utf-8"?>\n'
        '<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">\n'
        "<asset><up_axis>Z_UP</up_axis></asset>\n"
        '<library_effects><effect id="red-fx"><profile_COMMON><technique sid="common"><lambert>'
        "<diffuse><color>1 0 0 1</color></diffuse></lambert></technique></profile_COMMON>"
        "</effect></library_effects>\n"
        '<library_materials><material id="red"><instance_effect url="#red-fx"/></material>'
        "</library_materials>\n"
        '<library_geometries><geometry id="octa"><mesh>\n'
        f'<source id="octa-pos"><float_array id="octa-pos-array" count="{3 * len(OCTA_V)}">'
        f"{floats}</float_array><technique_common>"
        f'<accessor source="#octa-pos-array" count="{len(OCTA_V)}" stride="3">'
        '<param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>'
        "</accessor></technique_common></source>\n"
        '<vertices id="octa-vtx"><input semantic="POSITION" source="#octa-pos"/></vertices>\n'
        f'<triangles material="mat" count="{len(OCTA_F)}">'
        f'<input semantic="VERTEX" source="#octa-vtx" offset="0"/><p>{idx}</p></triangles>\n'
        "</mesh></geometry></library_geometries>\n"
        '<library_visual_scenes><visual_scene id="scene"><node id="octa-node">'
        '<instance_geometry url="#octa"><bind_material><technique_common>'
        '<instance_material symbol="mat" target="#red"/></technique_common></bind_material>'
        "</instance_geometry></node></visual_scene></library_visual_scenes>\n"
        '<scene><instance_visual_scene url="#scene"/></scene>\n'
        "</COLLADA>\n"
    )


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
    make_3mf_dae()


if __name__ == "__main__":
    main()
