# SPDX-License-Identifier: GPL-3.0-or-later
"""Mesh data in and out of Blender through the generic attribute API, never per element.

Reads fill preallocated contiguous arrays of the exact dtype with ``foreach_get``; writes go through
``foreach_set`` on the one attribute the user named.
"""

import functools

import bpy
import numpy as np
from mathutils import Vector

from ..core import meshdata
from ..core.errors import MeshError
from ..core.meshdata import MeshArrays

# Attributes that belong to Blender; a UV layer or coordinate attribute of ours may never take their names.
# Names starting with a dot are Blender's internal ones in every version; the others are found by asking
# the running Blender (:func:`blender_owned_names`), and these are owned by other supported versions: a
# UV map of that name made here would break the file there (5.0 keeps seams in 'uv_seam', 4.1 and newer
# custom normals in 'custom_normal').
_RESERVED_PREFIX = "."
_OWNED_BY_OTHER_VERSIONS = frozenset({"position", "sharp_face", "sharp_edge", "material_index", "crease_vert",
                                      "crease_edge", "uv_seam", "custom_normal", "bevel_weight_vert",
                                      "bevel_weight_edge"})
# Longest names tried when asking Blender for its own limit (5.x has none this side of it).
_NAME_PROBE = 1024


def read_mesh(mesh, normals: bool = False, edges: bool = False) -> MeshArrays:
    """The mesh's vertices, corners and faces (and face normals when asked) as :class:`MeshArrays`; with
    ``edges``, the mesh's own edge table too (what the unwrappers need; faster than finding the edges
    again), and Blender's own triangles of its faces (what it renders and bakes and every exporter
    writes: a layout is judged on them, see :meth:`MeshArrays.triangles`)."""
    n_vert, n_corner, n_face = len(mesh.vertices), len(mesh.loops), len(mesh.polygons)
    positions = np.empty(n_vert * 3, dtype=np.float32)
    corner_vert = np.empty(n_corner, dtype=np.int32)
    face_start = np.empty(n_face, dtype=np.int32)
    if n_vert:
        mesh.attributes["position"].data.foreach_get("vector", positions)
    if n_corner:
        mesh.attributes[".corner_vert"].data.foreach_get("value", corner_vert)
    if n_face:
        mesh.polygons.foreach_get("loop_start", face_start)
    face_normals = None
    if normals and n_face:
        face_normals = np.empty(n_face * 3, dtype=np.float32)
        mesh.polygon_normals.foreach_get("vector", face_normals)
        face_normals = face_normals.reshape(n_face, 3)
    arrays = MeshArrays(positions.reshape(n_vert, 3), corner_vert, face_start, face_normals, mesh.name)
    if edges and n_corner:
        corner_edge = np.empty(n_corner, dtype=np.int32)
        mesh.attributes[".corner_edge"].data.foreach_get("value", corner_edge)
        arrays.cache_edges(meshdata.edges_from(corner_edge, _edge_vertices(mesh), face_start))
        triangles = _face_triangles(mesh, face_start, n_corner)
        if triangles is not None:
            arrays.cache_triangles(triangles)
    return arrays


def _face_triangles(mesh, face_start, n_corner):
    """Blender's loop triangles as :func:`meshdata.polygon_triangles` orders them (each face's k - 2
    together, faces in order), or None when they do not come so."""
    corners = loop_triangles(mesh).astype(np.int64)
    owner = np.empty(corners.shape[0], dtype=np.int32)
    mesh.loop_triangles.foreach_get("polygon_index", owner)
    expected = np.repeat(np.arange(face_start.shape[0]), meshdata.face_sizes(face_start, n_corner) - 2)
    return corners if np.array_equal(owner, expected) else None


def _edge_vertices(mesh) -> np.ndarray:
    pairs = np.empty(len(mesh.edges) * 2, dtype=np.int32)
    if pairs.size:
        mesh.attributes[".edge_verts"].data.foreach_get("value", pairs)
    return pairs.reshape(-1, 2)


def read_seams(mesh) -> np.ndarray:
    """The vertex pairs of the edges marked as seams: ``returns (k, 2) int64``. Blender keeps the marks
    in an edge attribute (``.uv_seam`` up to 4.x, ``uv_seam`` from 5.0) that exists only while an edge
    is marked."""
    n_edge = len(mesh.edges)
    attribute = next((a for a in (mesh.attributes.get(".uv_seam"), mesh.attributes.get("uv_seam"))
                      if a is not None and a.domain == "EDGE" and a.data_type == "BOOLEAN"), None)
    if not n_edge or attribute is None:
        return np.zeros((0, 2), dtype=np.int64)
    seam = np.zeros(n_edge, dtype=bool)
    attribute.data.foreach_get("value", seam)
    return _edge_vertices(mesh)[seam].astype(np.int64)


def selected_faces(mesh) -> np.ndarray:
    """Edit Mode's face selection as stored on the mesh (after leaving Edit Mode): ``(f,) bool``."""
    selection = np.zeros(len(mesh.polygons), dtype=bool)
    attribute = mesh.attributes.get(".select_poly")
    if attribute is not None and selection.size:
        attribute.data.foreach_get("value", selection)
    return selection


@functools.cache
def blender_owned_names() -> frozenset:
    """The attribute names the running Blender keeps its own data in: found by making it use its seams,
    sharp edges and faces, creases, materials, selection, hiding, custom normals and UV pins on a scratch
    mesh (removed again) and reading the attributes it made, with the names other supported versions own."""
    mesh = bpy.data.meshes.new(".textury-probe")
    try:
        mesh.from_pydata([(0, 0, 0), (1, 0, 0), (0, 1, 0)], [], [(0, 1, 2)])
        mesh.update()
        mesh.edges[0].use_seam = mesh.edges[0].use_edge_sharp = True
        mesh.polygons[0].use_smooth = True
        mesh.polygons[0].material_index = 1
        for ensure in ("edge_creases_ensure", "vertex_creases_ensure"):
            if hasattr(mesh, ensure):
                getattr(mesh, ensure)()
        for elements in (mesh.vertices, mesh.edges, mesh.polygons):
            elements[0].select = elements[0].hide = True
        mesh.normals_split_custom_set([(0.0, 0.0, 1.0)] * 3)
        probe_uv = mesh.uv_layers.new(name=".textury-probe-uv")
        probe_uv.data[0].pin_uv = True
        found = {name for name in mesh.attributes.keys() if ".textury-probe-uv" not in name}
    finally:
        bpy.data.meshes.remove(mesh)
    return frozenset(found | _OWNED_BY_OTHER_VERSIONS)


@functools.cache
def name_limit() -> int:
    """The longest UV map name (in UTF-8 bytes) the running Blender keeps whole, found by trying on a scratch
    mesh (removed again): 67 in 4.2; none below :data:`_NAME_PROBE` in 5.x, which is then the limit."""
    mesh = bpy.data.meshes.new(".textury-probe")
    try:
        def kept(length):
            name = "n" * length
            layer = mesh.uv_layers.new(name=name, do_init=False)
            whole = layer is not None and layer.name == name
            if layer is not None:
                mesh.uv_layers.remove(layer)
            return whole

        if kept(_NAME_PROBE):
            return _NAME_PROBE
        low, high = 1, _NAME_PROBE  # kept(low), not kept(high)
        while high - low > 1:
            middle = (low + high) // 2
            low, high = (middle, high) if kept(middle) else (low, middle)
        return low
    finally:
        bpy.data.meshes.remove(mesh)


def check_layer_name(mesh, name: str, data_type: str, domain: str = "CORNER") -> None:
    """Raise :class:`MeshError` when ``name`` cannot hold our data (one of Blender's own attributes, too long
    for this Blender, or an attribute of another kind)."""
    check_name(name)
    attribute = mesh.attributes.get(name)
    if attribute is not None and (attribute.domain != domain or attribute.data_type != data_type):
        raise MeshError(
            f"'{mesh.name}' already has an attribute '{name}' of another kind "
            f"({attribute.domain.lower()} {attribute.data_type.lower()}); choose another name"
        )


def check_name(name: str) -> None:
    """Raise :class:`MeshError` when no mesh may have a layer called ``name`` (see :func:`check_layer_name`)."""
    if not name:
        raise MeshError("The layer needs a name")
    if name.startswith(_RESERVED_PREFIX) or name in blender_owned_names():
        raise MeshError(f"'{name}' is one of Blender's own attribute names; choose another layer name")
    limit = name_limit()
    if len(name.encode("utf-8")) > limit:
        raise MeshError(f"'{name[:24]}...' is {len(name.encode('utf-8'))} bytes long; this Blender keeps names of "
                        f"up to {limit} bytes: choose a shorter layer name")


def read_uv(mesh, name: str) -> np.ndarray | None:
    """The UV layer ``name`` as ``(c, 2) float32``, or None when the mesh has no such layer."""
    attribute = mesh.attributes.get(name)
    if attribute is None or name not in mesh.uv_layers:
        return None
    uv = np.empty(len(mesh.loops) * 2, dtype=np.float32)
    attribute.data.foreach_get("vector", uv)
    return uv.reshape(-1, 2)


def write_uv(mesh, name: str, corner_uv: np.ndarray) -> None:
    """Write ``corner_uv : (c, 2) float32`` into the UV layer ``name``, creating it if missing.

    Only that layer is touched; a new layer does not become the active one unless it is the mesh's first.
    """
    check_layer_name(mesh, name, "FLOAT2")
    if name not in mesh.uv_layers:
        layer = mesh.uv_layers.new(name=name, do_init=False)
        if layer is None:
            raise MeshError(f"'{mesh.name}' has the most UV maps Blender allows; remove one or reuse a name")
    data = np.ascontiguousarray(corner_uv, dtype=np.float32).reshape(-1)
    mesh.attributes[name].data.foreach_set("vector", data)
    mesh.update()


def write_corner_vectors(mesh, name: str, values: np.ndarray) -> None:
    """Write ``values : (c, 3) float32`` into the corner ``FLOAT_VECTOR`` attribute ``name`` (created if missing)."""
    check_layer_name(mesh, name, "FLOAT_VECTOR")
    attribute = mesh.attributes.get(name)
    if attribute is None:
        attribute = mesh.attributes.new(name=name, type="FLOAT_VECTOR", domain="CORNER")
    data = np.ascontiguousarray(values, dtype=np.float32).reshape(-1)
    attribute.data.foreach_set("vector", data)
    mesh.update()


def new_mesh(name: str, positions: np.ndarray, corner_vert: np.ndarray, face_start: np.ndarray):
    """A new Blender mesh from arrays, built with ``foreach_set`` (fast for millions of faces).

    ``positions : (n, 3)``, ``corner_vert : (c,) int``, ``face_start : (f,) int``; edges are derived.
    """
    mesh = bpy.data.meshes.new(name)
    mesh.vertices.add(positions.shape[0])
    mesh.loops.add(corner_vert.shape[0])
    mesh.polygons.add(face_start.shape[0])
    mesh.vertices.foreach_set("co", np.ascontiguousarray(positions, dtype=np.float32).reshape(-1))
    mesh.loops.foreach_set("vertex_index", np.ascontiguousarray(corner_vert, dtype=np.int32))
    mesh.polygons.foreach_set("loop_start", np.ascontiguousarray(face_start, dtype=np.int32))
    mesh.update(calc_edges=True)
    mesh.validate(clean_customdata=False)
    return mesh


def read_corner_normals(mesh) -> np.ndarray:
    """Blender's corner normals ``(c, 3) float32``: smooth, flat, sharp edges and custom normals as the
    viewport and Cycles shade with (``Mesh.corner_normals``)."""
    normals = np.empty(len(mesh.loops) * 3, dtype=np.float32)
    if normals.size:
        mesh.corner_normals.foreach_get("vector", normals)
    return normals.reshape(-1, 3)


def loop_triangles(mesh) -> np.ndarray:
    """The mesh's loop triangles as corner (loop) indices ``(m, 3) int32``."""
    mesh.calc_loop_triangles()
    corners = np.empty(len(mesh.loop_triangles) * 3, dtype=np.int32)
    mesh.loop_triangles.foreach_get("loops", corners)
    return corners.reshape(-1, 3)


def read_tangents(mesh, uv_name: str, corners: np.ndarray, corner_normals: np.ndarray, arrays: MeshArrays,
                  corner_uv: np.ndarray):
    """The MikkTSpace tangents and bitangent signs of the UV map ``uv_name`` at the triangle corners
    ``corners : (m, 3)`` (loop indices): ``returns (tangents (m, 3, 3), signs (m, 3)) float32``. ``arrays``
    and ``corner_uv`` are the mesh and that UV map as already read.

    ``Mesh.calc_tangents`` takes triangles and quads only; a mesh with n-gons is given to it as a scratch
    mesh of its loop triangles with the same UVs and the corner normals as custom normals, which gives the
    tangents Cycles bakes with. Nothing of the user's mesh changes (its tangents are freed afterwards)."""
    if arrays.n_faces and arrays.face_size().max() <= 4:
        return _loop_tangents(mesh, uv_name, corners)
    flat = corners.reshape(-1)
    scratch = new_mesh("Textury Tangents", arrays.positions, arrays.corner_vert[flat],
                       np.arange(0, flat.size, 3, dtype=np.int32))
    try:
        write_uv(scratch, uv_name, corner_uv[flat])
        scratch.shade_smooth()
        scratch.normals_split_custom_set(np.ascontiguousarray(corner_normals[flat], dtype=np.float32).reshape(-1, 3))
        return _loop_tangents(scratch, uv_name, np.arange(flat.size).reshape(-1, 3))
    finally:
        bpy.data.meshes.remove(scratch)


def _loop_tangents(mesh, uv_name, corners):
    mesh.calc_tangents(uvmap=uv_name)
    try:
        tangents = np.empty(len(mesh.loops) * 3, dtype=np.float32)
        signs = np.empty(len(mesh.loops), dtype=np.float32)
        mesh.loops.foreach_get("tangent", tangents)
        mesh.loops.foreach_get("bitangent_sign", signs)
    finally:
        mesh.free_tangents()
    return tangents.reshape(-1, 3)[corners], signs[corners]


def world_bounds(objects):
    """The world-space box round ``objects``' bounding boxes: ``returns (low, high)`` Vectors."""
    corners = [obj.matrix_world @ Vector(corner) for obj in objects for corner in obj.bound_box]
    low = Vector((min(c.x for c in corners), min(c.y for c in corners), min(c.z for c in corners)))
    high = Vector((max(c.x for c in corners), max(c.y for c in corners), max(c.z for c in corners)))
    return low, high


def world_centre(obj):
    """The centre of ``obj``'s bounding box in world space (a Vector)."""
    low, high = world_bounds([obj])
    return (low + high) / 2
