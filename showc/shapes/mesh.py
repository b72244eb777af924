"""Mesh shapes (trimesh: STL, OBJ, PLY, GLB/GLTF, OFF, 3MF, DAE): surface or volume targets.

``fill: surface`` spreads drones evenly over the surface (area-weighted dense
candidates, a stratified start, then repulsion projected onto the surface);
``fill: volume`` puts them on a face-centred cubic lattice inside a watertight mesh.
Colours come from the mesh's vertex or face colours or its texture, when present.

Costs are bounded before the expensive step (:mod:`showc.shapes.mesh_guard`): the file
size, faces over every instance of the scene graph (from the file's own structure, then
again before the instances are concatenated), a 3MF's unzipped size, XML entities, texture
pixels (before decoding) and the files a glTF/OBJ/DAE refers to.
"""

from __future__ import annotations

import contextlib
import logging
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
from scipy.spatial import cKDTree

from showc.model import InputError, ShapeSpec, escaped
from showc.shapes import mesh_guard
from showc.shapes.base import Local, Param, ShapeKind
from showc.shapes.lattice import fcc_lattice, lattice_fit
from showc.shapes.relax import relax

MAX_BYTES = mesh_guard.MAX_BYTES  # refuse larger mesh files (and more unzipped 3MF content)
MAX_FACES = mesh_guard.MAX_FACES
FORMATS = ("stl", "obj", "ply", "glb", "gltf", "off", "3mf", "dae")


def load_mesh(path: Path, where: Any = None):
    """Read ``path`` into one ``trimesh.Trimesh`` (scenes are flattened), checked.

    Raises InputError for a file that is too large (in bytes, unzipped, faces over all
    instances, texture pixels), unreadable, empty, without faces or with non-finite
    coordinates.
    """
    import trimesh

    path = Path(path)
    name = escaped(path.name)
    ext = path.suffix.lower().lstrip(".")
    if ext not in FORMATS:
        raise InputError(
            where, f"{name}: unsupported mesh format '.{ext}' (use: {', '.join(FORMATS)})"
        )
    size = path.stat().st_size
    if size > MAX_BYTES:
        raise InputError(
            where,
            f"{name}: mesh file is {size / 2**20:.0f} MiB, over the {MAX_BYTES // 2**20} MiB limit",
        )
    if size == 0:
        raise InputError(where, f"{name}: mesh file is empty")
    mesh_guard.check_file(path, ext, where, name)
    with _quiet_trimesh():
        try:
            scene = trimesh.load_scene(str(path), process=False, resolver=mesh_guard.resolver(path))
        except InputError:
            raise
        except Exception as exc:  # trimesh raises many kinds; report them as one line
            raise InputError(where, f"{name}: cannot read mesh: {_first_line(exc)}") from None
    mesh_guard.check_scene(scene, where, name)
    try:
        loaded = scene.to_mesh()  # what trimesh.load(force="mesh") returns
        if isinstance(loaded, trimesh.Trimesh):
            if not np.isfinite(np.asarray(loaded.vertices, dtype=float)).all():
                raise InputError(where, f"{name}: the mesh has NaN or infinite vertex coordinates")
            # no vertex merging here: it would average per-corner colours across faces
            loaded.remove_unreferenced_vertices()
    except InputError:
        raise
    except Exception as exc:
        raise InputError(where, f"{name}: cannot read mesh: {_first_line(exc)}") from None
    if not isinstance(loaded, trimesh.Trimesh):
        raise InputError(where, f"{name}: no triangle mesh in the file")
    if len(loaded.faces) == 0:
        raise InputError(where, f"{name}: the mesh has no faces (a point cloud or empty file?)")
    if len(loaded.faces) > MAX_FACES:
        raise InputError(where, f"{name}: {len(loaded.faces)} faces, over the {MAX_FACES} limit")
    if not np.isfinite(loaded.vertices).all():
        raise InputError(where, f"{name}: the mesh has NaN or infinite vertex coordinates")
    with np.errstate(over="ignore", invalid="ignore"):
        extent_ok = np.isfinite(np.ptp(loaded.vertices, axis=0)).all() and np.isfinite(loaded.area)
    if not extent_ok or np.abs(loaded.vertices).max() > 1e150:
        raise InputError(where, f"{name}: the mesh coordinates are too large to measure")
    if loaded.area <= 0:
        raise InputError(where, f"{name}: the mesh has zero surface area")
    return loaded


@contextlib.contextmanager
def _quiet_trimesh() -> Iterator[None]:
    """trimesh logs tracebacks (e.g. 'failed to extract face_normals') while it falls back
    between readers; the library never prints, so its records are dropped while loading."""
    log = logging.getLogger("trimesh")
    handler = logging.NullHandler()
    propagate = log.propagate
    log.addHandler(handler)
    log.propagate = False
    try:
        yield
    finally:
        log.removeHandler(handler)
        log.propagate = propagate


def _first_line(exc: Exception) -> str:
    text = str(exc).strip()
    return escaped(text.splitlines()[0][:200]) if text else type(exc).__name__


def mesh_colors(m) -> tuple[str, np.ndarray | None]:
    """('vertex', (V, 4)) or ('face', (F, 4)) uint8 colours, or ('none', None)."""
    vis = m.visual
    kind = getattr(vis, "kind", None)
    try:
        if kind == "texture":
            vis = vis.to_color()
            kind = vis.kind
        if kind == "vertex":
            c = np.asarray(vis.vertex_colors, dtype=np.uint8)
            if len(c) == len(m.vertices):
                return "vertex", c
        if kind == "face":
            c = np.asarray(vis.face_colors, dtype=np.uint8)
            if len(c) == len(m.faces):
                return "face", c
    except Exception:  # a broken texture falls back to no colours
        return "none", None
    return "none", None


def _candidates(
    m, count: int, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Area-weighted random surface points: (points (M,3), face (M,), barycentric (M,3))."""
    areas = m.area_faces
    cdf = np.cumsum(areas)
    face = np.searchsorted(cdf, rng.random(count) * cdf[-1], side="right")
    face = np.minimum(face, len(areas) - 1)
    r1, r2 = rng.random(count), rng.random(count)
    s1 = np.sqrt(r1)
    bary = np.column_stack([1.0 - s1, s1 * (1.0 - r2), s1 * r2])
    tri = m.triangles[face]
    pts = np.einsum("mi,mij->mj", bary, tri)
    return pts, face, bary


def surface_points(m, n: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Exactly ``n`` evenly spread points on the surface of trimesh ``m``.

    Returns ``(points (n, 3), candidate index (n,))`` where the index refers to the
    dense candidate set used for projection (its face and barycentric coordinates are
    returned by :func:`surface_sample`).
    """
    pts, cand, _ = surface_sample(m, n, rng)
    return pts, cand


def surface_sample(m, n: int, rng: np.random.Generator):
    """(points (n, 3), nearest-candidate face (n,), barycentric (n, 3))."""
    area = float(m.area)
    spacing = float(np.sqrt(2.0 * area / (np.sqrt(3.0) * n)))
    count = int(np.clip(10 * n, 20_000, 200_000))
    cand, face, bary = _candidates(m, count, rng)
    tree = cKDTree(cand)
    triangles = m.triangles
    # stratified start: one candidate per occupied voxel, the voxel size chosen so that
    # at least n voxels are occupied
    cell = spacing
    for _ in range(40):
        v = np.floor((cand - cand.min(axis=0)) / cell).astype(np.int64)
        key = (v[:, 0] * 2_097_152 + v[:, 1]) * 2_097_152 + v[:, 2]
        _, first = np.unique(key, return_index=True)
        if len(first) >= n:
            break
        cell *= 0.85
    if len(first) >= n:
        start = cand[np.sort(rng.choice(first, size=n, replace=False))]
    else:
        start = cand[rng.choice(count, size=n, replace=False)]

    last: dict[str, np.ndarray] = {}

    def project(p: np.ndarray) -> np.ndarray:
        # exact closest point on the triangle of the nearest dense candidate
        _, i = tree.query(p)
        q = closest_point_on_triangles(triangles[face[i]], p)
        last["p"], last["i"] = q, i
        return q

    normals = np.asarray(m.face_normals, dtype=float)

    def tangent(p: np.ndarray, move: np.ndarray) -> np.ndarray:
        if "p" in last and last["p"] is p:
            i = last["i"]  # p came straight from project: reuse its candidate
        else:
            _, i = tree.query(p)
        nrm = normals[face[i]]
        return move - np.einsum("ij,ij->i", move, nrm)[:, None] * nrm

    # spread toward 0.9 x the ideal spacing (evenness and coverage), then polish: push
    # apart only the pairs still closer than 0.82 x, which raises the minimum
    pts = relax(project(start), project, spacing, iterations=40, target=0.9, tangent=tangent)
    pts = relax(pts, project, spacing, iterations=20, target=0.82, tangent=tangent)
    pts = _at_least_fps(pts, cand, project, tangent, spacing)
    _, i = tree.query(pts)
    return pts, face[i], bary[i]


def _at_least_fps(pts, cand, project, tangent, spacing: float) -> np.ndarray:
    """``pts`` (n, 3), unless greedy farthest-point sampling of the candidates (M, 3)
    spaces n points wider: then FPS relaxed on the surface (best iterate kept, so never
    below the FPS spacing)."""
    from showc.shapes.fps import farthest_point_indices
    from showc.shapes.quality import min_spacing

    n = len(pts)
    if n < 3:
        return pts
    start = int(np.argmax(np.linalg.norm(cand - cand.mean(axis=0), axis=1)))
    fps = cand[farthest_point_indices(cand, n, start)]
    if min_spacing(pts) >= min_spacing(fps):
        return pts
    q = relax(fps, project, spacing, iterations=40, target=0.9, tangent=tangent)
    q = relax(q, project, spacing, iterations=20, target=0.82, tangent=tangent)
    return q if min_spacing(q) > min_spacing(pts) else pts


def closest_point_on_triangles(tri: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Closest point (n, 3) on triangle ``tri[i]`` (n, 3, 3) to ``p[i]`` (n, 3)."""
    from trimesh.triangles import closest_point

    return np.asarray(closest_point(tri, p), dtype=float)


def volume_points(m, n: int, where: Any = None, name: str = "mesh") -> np.ndarray:
    """Exactly ``n`` points (n, 3) on an FCC lattice inside watertight mesh ``m``."""
    m = m.copy()
    m.merge_vertices(merge_tex=True, merge_norm=True)  # close seams split for UVs/colours
    if not m.is_watertight:
        raise InputError(
            where,
            f"{name}: the mesh is not watertight (has holes or open edges), so it has no inside for "
            "fill: volume; use fill: surface or close the mesh",
        )
    volume = abs(float(m.volume))
    if volume <= 0:
        raise InputError(where, f"{name}: the mesh encloses no volume")
    lo, hi = m.bounds
    a0 = (volume * np.sqrt(2.0) / n) ** (1.0 / 3.0)
    inside = RayParity(m)

    def rim(p: np.ndarray) -> np.ndarray:
        from trimesh.proximity import closest_point

        _, d, _ = closest_point(m, p)
        return d

    try:
        pts = lattice_fit(lambda a: fcc_lattice(lo, hi, a), inside, n, a0, boundary_distance=rim)
    except ValueError:
        raise InputError(
            where,
            f"{name}: the mesh is too thin to hold {n} drones on a lattice; use fill: surface",
        ) from None
    return _volume_at_least_fps(pts, lo, hi, a0, inside)


FPS_VOLUME_MAX = 5_000
"""Up to this many drones the lattice is compared with farthest-point sampling of the
interior (a thin box of 50 drones: the lattice reached 0.72x FPS); above it the lattice's
finite-size loss is gone (1.3x FPS at 1,000 on a box, torus and the rocket)."""


def _volume_at_least_fps(pts: np.ndarray, lo, hi, a0: float, inside) -> np.ndarray:
    """``pts`` (n, 3), or greedy farthest-point sampling of a fine interior lattice (about
    27 candidates per drone) when that spaces the n drones wider."""
    from showc.shapes.fps import farthest_point_indices
    from showc.shapes.quality import min_spacing

    n = len(pts)
    if n < 3 or n > FPS_VOLUME_MAX:
        return pts
    cand = fcc_lattice(lo, hi, a0 / 3.0)
    cand = cand[inside(cand)]
    if len(cand) < 4 * n:
        return pts
    start = int(np.argmax(np.linalg.norm(cand - cand.mean(axis=0), axis=1)))
    fps = cand[farthest_point_indices(cand, n, start)]
    return fps if min_spacing(fps) > min_spacing(pts) else pts


class RayParity:
    """Inside test for a watertight mesh: parity of crossings of a vertical ray.

    Points sharing an (x, y) column (as lattice points do) share one ray; the ray's
    crossings are found with a shapely STRtree over the triangles' xy projections.
    ``RayParity(mesh)(points (P, 3)) -> (P,) bool``.
    """

    def __init__(self, m) -> None:
        import shapely

        tri = np.asarray(m.triangles, dtype=float)
        e1 = tri[:, 1, :2] - tri[:, 0, :2]
        e2 = tri[:, 2, :2] - tri[:, 0, :2]
        area2 = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
        scale = float(np.ptp(tri.reshape(-1, 3), axis=0).max())
        keep = np.abs(area2) > 1e-14 * scale * scale
        self.tri = tri[keep]
        self.area2 = area2[keep]
        self.tree = shapely.STRtree(shapely.polygons(self.tri[:, :, :2]))
        # an irrational-ish nudge keeps rays off shared edges and vertices
        self.nudge = np.array([0.7390851332, 0.5772156649]) * 1e-7 * scale
        self.zmin = float(tri[:, :, 2].min())
        self.zspan = float(np.ptp(tri[:, :, 2])) + 1.0

    def __call__(self, p: np.ndarray) -> np.ndarray:
        import shapely

        p = np.asarray(p, dtype=float)
        if len(p) == 0:
            return np.zeros(0, dtype=bool)
        cols, inv = np.unique(p[:, :2], axis=0, return_inverse=True)
        inv = inv.ravel()
        xy = cols + self.nudge
        ci, ti = self.tree.query(shapely.points(xy), predicate="intersects")
        t = self.tri[ti]
        q = xy[ci]
        # barycentric coordinates of q in the projected triangle, then the hit height
        v0, v1, v2 = t[:, 0], t[:, 1], t[:, 2]
        d = self.area2[ti]
        w1 = (
            (q[:, 0] - v0[:, 0]) * (v2[:, 1] - v0[:, 1])
            - (q[:, 1] - v0[:, 1]) * (v2[:, 0] - v0[:, 0])
        ) / d
        w2 = (
            (v1[:, 0] - v0[:, 0]) * (q[:, 1] - v0[:, 1])
            - (v1[:, 1] - v0[:, 1]) * (q[:, 0] - v0[:, 0])
        ) / d
        z = v0[:, 2] + w1 * (v1[:, 2] - v0[:, 2]) + w2 * (v2[:, 2] - v0[:, 2])
        width = 2.0 * self.zspan + np.abs(p[:, 2] - self.zmin).max()
        hit_key = np.sort(ci * width + (z - self.zmin))
        end = np.searchsorted(hit_key, (np.arange(len(cols)) + 1) * width, side="left")
        pos = np.searchsorted(hit_key, inv * width + (p[:, 2] - self.zmin), side="right")
        above = end[inv] - pos
        return (above % 2) == 1


def sample_mesh(spec: ShapeSpec, params: dict[str, Any], n: int, rng: np.random.Generator) -> Local:
    path = params["path"]
    where = spec.loc("path")
    m = load_mesh(path, where)
    kind, col = mesh_colors(m)
    if spec.fill == "volume":
        pts = volume_points(m, n, where, path.name)
        colors = None
        if kind != "none":
            # colour of the nearest surface point (dense candidates)
            cand, face, bary = _candidates(m, int(np.clip(10 * n, 50_000, 400_000)), rng)
            _, i = cKDTree(cand).query(pts)
            colors = _color_at(m, kind, col, face[i], bary[i])
    else:
        pts, face, bary = surface_sample(m, n, rng)
        colors = _color_at(m, kind, col, face, bary) if kind != "none" else None
    return Local(pts, colors, np.asarray(m.vertices, dtype=float))


def _color_at(
    m, kind: str, col: np.ndarray, face: np.ndarray, bary: np.ndarray | None
) -> np.ndarray:
    if kind == "face":
        return col[face]
    corners = col[m.faces[face]].astype(float)  # (n, 3, 4)
    if bary is None:
        bary = np.full((len(face), 3), 1.0 / 3.0)
    return np.clip(np.rint(np.einsum("ni,nic->nc", bary, corners)), 0, 255).astype(np.uint8)


KIND = ShapeKind(
    sample_mesh,
    {"path": Param("path")},
    fills=("surface", "volume"),
    needs_size=True,
    doc="mesh file: STL, OBJ, PLY, GLB/GLTF, OFF, 3MF, DAE",
)
