"""Bound what a mesh file costs before trimesh builds it.

A small file can describe a huge mesh: a glTF whose 800 nodes (or 800 meshes) share one
accessor, a COLLADA or 3MF whose nodes instance each other in a binary tree (2^25 copies
from 7 kB), a 3MF zip bomb, an XML entity bomb, a texture of 144 megapixels in a 450 kB
PNG, a glTF buffer that is a FIFO. Each is measured here from the file's own structure
(JSON chunk, XML events, zip directory, image headers) and refused with one line before
any geometry is allocated.

``check_file(path, ext, where, name)`` runs before loading; ``check_scene(scene, ...)``
after ``trimesh.load_scene`` and before the instances are concatenated.
"""

from __future__ import annotations

import itertools
import json
import os
import re
import struct
from collections.abc import Iterable
from pathlib import Path
from typing import Any
from xml.sax.handler import ContentHandler

from showc.model import InputError

MAX_BYTES = 256 * 1024 * 1024  # a mesh file, the files it refers to, a 3MF unzipped
MAX_FACES = 5_000_000  # every instance counted: ~1 GB to concatenate and sample
MAX_INSTANCES = 100_000  # scene-graph nodes once every reference is expanded
MAX_DEPTH = 100  # scene-graph nesting
MAX_TEXTURE_PIXELS = 4096 * 4096  # all textures together; decoded to RGBA and sampled
_TEXTURE_SLOTS = (
    "image",
    "baseColorTexture",
    "metallicRoughnessTexture",
    "normalTexture",
    "occlusionTexture",
    "emissiveTexture",
)


# --------------------------------------------------------------------------- expansion


def expand(
    own: dict[Any, int], children: dict[Any, list[Any]], roots: Iterable[Any], where: Any, name: str
) -> tuple[int, int]:
    """(instances, faces) of a scene graph once every shared reference is copied out.

    ``own[k]`` faces node ``k`` draws itself; ``children[k]`` the nodes it instances. Shared
    subtrees are counted once per use but evaluated once (memoised), so a 2^25 binary tree
    costs 25 steps. InputError on a cycle, nesting over MAX_DEPTH, or totals over
    MAX_INSTANCES / MAX_FACES.
    """
    memo: dict[Any, tuple[int, int]] = {}
    active: set[Any] = set()

    def visit(k: Any, depth: int) -> tuple[int, int]:
        if k in memo:
            return memo[k]
        if k in active:
            raise InputError(where, f"{name}: the scene graph refers to itself (a cycle)")
        if depth > MAX_DEPTH:
            raise InputError(where, f"{name}: the scene graph is nested over {MAX_DEPTH} deep")
        active.add(k)
        inst, faces = 1, own.get(k, 0)
        for c in children.get(k, ()):
            i, f = visit(c, depth + 1)
            inst, faces = inst + i, faces + f
            if inst > MAX_INSTANCES or faces > MAX_FACES:
                break
        active.discard(k)
        memo[k] = (inst, faces)
        return inst, faces

    inst = faces = 0
    for r in roots:
        i, f = visit(r, 0)
        inst, faces = inst + i, faces + f
        if inst > MAX_INSTANCES or faces > MAX_FACES:
            break
    _limit(inst, faces, where, name)
    return inst, faces


def _limit(instances: int, faces: int, where: Any, name: str) -> None:
    if faces > MAX_FACES:
        raise InputError(
            where,
            f"{name}: over {MAX_FACES:,} faces counting every instance in the scene "
            f"(at least {faces:,}); simplify the model",
        )
    if instances > MAX_INSTANCES:
        raise InputError(
            where,
            f"{name}: over {MAX_INSTANCES:,} scene nodes once instances are expanded; "
            "simplify the model",
        )


# --------------------------------------------------------------------------- glTF


def _gltf_json(path: Path, ext: str) -> dict:
    with path.open("rb") as fh:
        if ext == "glb":
            head = fh.read(20)
            if len(head) < 20 or head[:4] != b"glTF":
                raise ValueError("not a GLB file (no glTF header)")
            length, kind = struct.unpack("<I4s", head[12:20])
            if kind != b"JSON" or length > MAX_BYTES:
                raise ValueError("the GLB does not start with a JSON chunk")
            return json.loads(fh.read(length))
        return json.loads(fh.read(MAX_BYTES + 1))


def _gltf(path: Path, ext: str, where: Any, name: str) -> None:
    try:
        doc = _gltf_json(path, ext)
        accessors = doc.get("accessors", [])
        mesh_faces = []
        for mesh in doc.get("meshes", []):
            total = 0
            for prim in mesh.get("primitives", []):
                ref = prim["indices"] if "indices" in prim else prim["attributes"]["POSITION"]
                count = int(accessors[ref]["count"])
                mode = int(prim.get("mode", 4))
                total += count // 3 if mode == 4 else max(count - 2, 0) if mode in (5, 6) else 0
            mesh_faces.append(total)
        nodes = doc.get("nodes", [])
        own = {i: mesh_faces[int(n["mesh"])] for i, n in enumerate(nodes) if "mesh" in n}
        children = {i: [int(c) for c in n.get("children", [])] for i, n in enumerate(nodes)}
        scenes = doc.get("scenes") or [{"nodes": list(range(len(nodes)))}]
        roots = [int(r) for s in scenes for r in s.get("nodes", [])]
        if any(not 0 <= r < len(nodes) for r in itertools.chain(roots, *children.values())):
            raise ValueError("a node index is out of range")
    except InputError:
        raise
    except (ValueError, KeyError, IndexError, TypeError, AttributeError, OverflowError) as exc:
        raise InputError(
            where, f"{name}: cannot read mesh: not a valid glTF file ({exc})"
        ) from None
    _limit(1, sum(mesh_faces), where, name)  # every mesh is built once, used or not
    expand(own, children, roots, where, name)


# --------------------------------------------------------------------------- XML (DAE, 3MF)


class _Structure(ContentHandler):
    """SAX handler: the instancing graph of a COLLADA or 3MF document, no tree kept.

    COLLADA: every <node> is a graph node; <instance_geometry> adds the geometry's faces
    (the ``count`` of its <triangles>/<polylist>/<polygons>/...), <instance_node> and child
    <node>s are children; roots are the nodes of every <visual_scene>. 3MF: every <object>
    is a node with its <triangle> count; <component>s are children; <build> <item>s roots.
    """

    def __init__(self) -> None:
        super().__init__()
        self.geometry: dict[str, int] = {}
        self.own: dict[Any, int] = {}
        self.children: dict[Any, list[Any]] = {}
        self.ids: dict[str, Any] = {}
        self.roots: list[Any] = []
        self.refs: list[tuple[Any, str]] = []  # (node, referenced id), resolved at the end
        self.geo_refs: list[tuple[Any, str]] = []
        self.stack: list[Any] = []
        self.in_scene = False
        self.geom: str | None = None
        self.count = 0

    # xml.sax ContentHandler protocol (without namespaces: names may carry a prefix)
    def startElement(self, qname: str, attrs: Any) -> None:
        tag = qname.rsplit(":", 1)[-1]
        get = attrs.get
        if tag == "geometry":
            self.geom = get("id", "")
            self.geometry[self.geom] = 0
        elif tag in ("triangles", "polylist", "polygons", "trifans", "tristrips", "lines"):
            if self.geom is not None and tag != "lines":
                self.geometry[self.geom] += max(int(get("count", "0") or 0), 0)
        elif tag == "visual_scene":
            self.in_scene = True
        elif tag in ("node", "object"):
            key = self.count
            self.count += 1
            self.own[key], self.children[key] = 0, []
            if get("id"):
                self.ids[get("id")] = key
            if self.stack:
                if tag == "node":
                    self.children[self.stack[-1]].append(key)
            elif self.in_scene:
                self.roots.append(key)
            self.stack.append(key)
        elif tag == "triangle" and self.stack:
            self.own[self.stack[-1]] += 1
        elif tag == "instance_geometry" and self.stack:
            self.geo_refs.append((self.stack[-1], get("url", "").lstrip("#")))
        elif tag == "instance_node" and self.stack:
            self.refs.append((self.stack[-1], get("url", "").lstrip("#")))
        elif tag == "component" and self.stack:
            self.refs.append((self.stack[-1], get("objectid", "")))
        elif tag == "item":
            self.refs.append((None, get("objectid", "")))

    def endElement(self, qname: str) -> None:
        tag = qname.rsplit(":", 1)[-1]
        if tag in ("node", "object"):
            self.stack.pop()
        elif tag == "geometry":
            self.geom = None
        elif tag == "visual_scene":
            self.in_scene = False

    def graph(self) -> tuple[dict[Any, int], dict[Any, list[Any]], list[Any]]:
        for node, gid in self.geo_refs:
            self.own[node] += self.geometry.get(gid, 0)
        roots = list(self.roots)
        for node, ref in self.refs:
            if ref in self.ids:
                if node is None:
                    roots.append(self.ids[ref])
                else:
                    self.children[node].append(self.ids[ref])
        return self.own, self.children, roots


def _xml(data: bytes | Path, where: Any, name: str) -> _Structure:
    from xml.sax import SAXException

    import defusedxml
    import defusedxml.sax

    handler = _Structure()
    try:
        if isinstance(data, Path):
            defusedxml.sax.parse(str(data), handler, forbid_entities=True)
        else:
            defusedxml.sax.parseString(data, handler, forbid_entities=True)
    except defusedxml.DefusedXmlException:
        raise InputError(
            where, f"{name}: the file declares XML entities; refused for safety"
        ) from None
    except (SAXException, ValueError) as exc:
        raise InputError(where, f"{name}: cannot read mesh: not valid XML ({exc})") from None
    return handler


def _threemf(path: Path, where: Any, name: str) -> None:
    import zipfile

    try:
        with zipfile.ZipFile(path) as zf:
            infos = zf.infolist()
            total = sum(i.file_size for i in infos)
            if total > MAX_BYTES:
                raise InputError(
                    where,
                    f"{name}: the 3MF archive unzips to {total / 2**20:.0f} MiB, over the "
                    f"{MAX_BYTES // 2**20} MiB limit",
                )
            for info in infos:
                if info.filename.lower().endswith((".model", ".rels", ".xml")):
                    handler = _xml(zf.read(info), where, name)
                    if info.filename.lower().endswith(".model"):
                        expand(*handler.graph(), where, name)
    except zipfile.BadZipFile:
        raise InputError(
            where, f"{name}: cannot read mesh: not a 3MF file (not a zip archive)"
        ) from None


def check_file(path: Path, ext: str, where: Any, name: str) -> None:
    """Refuse, from the file's structure alone, a mesh that would cost too much to build."""
    if ext in ("glb", "gltf"):
        _gltf(path, ext, where, name)
    elif ext == "dae":
        expand(*_xml(path, where, name).graph(), where, name)
    elif ext == "3mf":
        _threemf(path, where, name)


# --------------------------------------------------------------------------- loaded scene


def check_scene(scene: Any, where: Any, name: str) -> None:
    """Faces over every instance of a loaded trimesh Scene and its texture pixels (read from
    the image headers, not decoded), before the instances are concatenated."""
    faces = 0
    for geom_name, nodes in scene.graph.geometry_nodes.items():
        f = getattr(scene.geometry.get(geom_name), "faces", None)
        if f is not None:
            faces += len(nodes) * len(f)
    _limit(1, faces, where, name)
    pixels = 0
    for geom in scene.geometry.values():
        material = getattr(getattr(geom, "visual", None), "material", None)
        for slot in _TEXTURE_SLOTS:
            size = getattr(getattr(material, slot, None), "size", None)
            if isinstance(size, tuple) and len(size) == 2:
                pixels += int(size[0]) * int(size[1])
    if pixels > MAX_TEXTURE_PIXELS:
        raise InputError(
            where,
            f"{name}: textures of {pixels / 1e6:.1f} megapixels, over the "
            f"{MAX_TEXTURE_PIXELS / 1e6:.1f} allowed (one 4096 x 4096 image); shrink them",
        )


_SCHEME = re.compile(r"^[A-Za-z][A-Za-z0-9+.-]*:")


def confined(root: Path, name: str) -> Path:
    """The file ``name`` (as a mesh writes it: a glTF ``uri``, an OBJ ``mtllib``, a DAE
    image) inside the folder ``root`` (already resolved), links followed. ValueError with a
    user-facing message for a URL, an absolute path, a ``..`` escape or a link leading out."""
    raw = name.strip()
    if _SCHEME.match(raw) and not raw.lower().startswith("data:"):
        raise ValueError(f"refers to {raw[:80]!r}: only files beside the mesh are read")
    if raw.startswith(("/", "\\")) or re.match(r"^[A-Za-z]:[\\/]", raw):
        raise ValueError(f"refers to {raw[:80]!r}, an absolute path outside the mesh's folder")
    full = (root / raw).resolve()
    if not full.is_relative_to(root):
        lexical = os.path.normpath(root / raw)
        how = "a link leading" if Path(lexical).is_relative_to(root) else "a path"
        raise ValueError(f"refers to {raw[:80]!r}, {how} outside the mesh's folder (refused)")
    return full


def resolver(path: Path) -> Any:
    """A trimesh resolver for the files a mesh refers to (glTF buffers and images, OBJ
    materials and textures, DAE images): regular files inside the mesh file's folder (itself
    inside the show's folder), MAX_BYTES in all. URLs, absolute paths, ``..`` escapes and
    links leading out of the folder are refused (:func:`confined`), whatever trimesh's own
    policy; a FIFO or a device, which would block or never end, is refused too."""
    from trimesh.resolvers import FilePathResolver

    budget = [MAX_BYTES]
    root = Path(path).resolve().parent

    class Bounded(FilePathResolver):
        def get(self, name: str) -> bytes:
            full = confined(root, name)
            if not full.exists():  # trimesh's leniency: a texture found by its bare name
                full = confined(root, os.path.basename(name.strip().replace("\\", "/")))
            if not full.exists():
                raise FileNotFoundError(f"{name.strip()[:80]!r} not found beside the mesh")
            if not full.is_file():
                raise ValueError(f"{name.strip()[:80]!r} is not a regular file")
            size = full.stat().st_size
            if size > budget[0]:
                raise ValueError(f"{name!r} is over the {MAX_BYTES // 2**20} MiB limit")
            budget[0] -= size
            with open(full, "rb") as fh:
                return fh.read(size)

        def namespaced(self, namespace: str) -> Bounded:
            child = Bounded(str(Path(path).resolve()))
            child.get = self.get  # type: ignore[method-assign]
            return child

    return Bounded(str(Path(path).resolve()))
