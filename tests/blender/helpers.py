# SPDX-License-Identifier: GPL-3.0-or-later
"""Helpers for the Blender tier. Reads go through the per-element RNA paths (``mesh.loops``,
``uv_layers[...].data``), independent of the attribute API that the add-on itself uses."""

from pathlib import Path

import bpy
import numpy as np

from addon.core.meshdata import MeshArrays

ROOT = Path(__file__).resolve().parents[2]
SAMPLES = ROOT / "samples"


def select_only(*objects):
    for obj in bpy.context.view_layer.objects:
        obj.select_set(False)
    for obj in objects:
        obj.select_set(True)
    bpy.context.view_layer.objects.active = objects[0] if objects else None


def load_sample(name: str):
    """Import the sample ``samples/<name>.obj`` (OBJ, so that Blender 4.2 and 5.3 read the same file),
    selected and active."""
    before = set(bpy.data.objects)
    bpy.ops.wm.obj_import(filepath=str(SAMPLES / f"{name}.obj"))
    (obj,) = set(bpy.data.objects) - before
    obj.name = name
    select_only(obj)
    # The importer turns the file's Y-up frame into Blender's as an object rotation; bake it into the
    # mesh so that local coordinates are the sample's Blender coordinates (+Z up), as mappings read them.
    bpy.ops.object.transform_apply(location=False, rotation=True, scale=True)
    return obj


def edit_with_faces_selected(obj, selected) -> None:
    """Enter Edit Mode on ``obj`` with exactly the faces in ``selected`` ((f,) bool) selected."""
    import bmesh  # noqa: PLC0415

    bpy.ops.object.mode_set(mode="EDIT")
    bpy.ops.mesh.select_all(action="DESELECT")
    edit = bmesh.from_edit_mesh(obj.data)
    edit.faces.ensure_lookup_table()
    for index in np.flatnonzero(selected):
        edit.faces[index].select_set(True)
    bmesh.update_edit_mesh(obj.data)


def map_selected_faces(obj, selected, **options):
    """Run ``textury.map_uv`` in Edit Mode on the faces in ``selected`` only (the layer is ``UVMap``);
    ``returns (layer before, layer after, selected corners)``, back in Object Mode."""
    mesh = obj.data
    before = uv_of(mesh, "UVMap").copy()
    edit_with_faces_selected(obj, selected)
    assert bpy.ops.textury.map_uv(uv_layer="UVMap", **options) == {"FINISHED"}
    assert bpy.context.mode == "EDIT_MESH"
    bpy.ops.object.mode_set(mode="OBJECT")
    corner_selected = np.repeat(selected, [p.loop_total for p in mesh.polygons])
    return before, uv_of(mesh, "UVMap"), corner_selected


def uv_of(mesh, name: str) -> np.ndarray:
    """The UV layer through ``uv_layers[name].data`` (the slow, independent path): ``(c, 2) float32``."""
    data = np.empty(len(mesh.loops) * 2, dtype=np.float32)
    mesh.uv_layers[name].data.foreach_get("uv", data)
    return data.reshape(-1, 2)


def slow_arrays(mesh) -> MeshArrays:
    """The mesh read through ``vertices``, ``loops`` and ``polygons`` rather than the attribute API."""
    positions = np.empty(len(mesh.vertices) * 3, dtype=np.float32)
    mesh.vertices.foreach_get("co", positions)
    corner_vert = np.empty(len(mesh.loops), dtype=np.int32)
    mesh.loops.foreach_get("vertex_index", corner_vert)
    face_start = np.empty(len(mesh.polygons), dtype=np.int32)
    mesh.polygons.foreach_get("loop_start", face_start)
    normals = np.empty(len(mesh.polygons) * 3, dtype=np.float32)
    mesh.polygons.foreach_get("normal", normals)
    return MeshArrays(positions.reshape(-1, 3), corner_vert, face_start, normals.reshape(-1, 3), mesh.name)


def loop_triangles(mesh) -> np.ndarray:
    """Blender's own triangles of the faces (what it renders), read through ``loop_triangles``: ``returns
    (t, 3) int64`` corners, in polygon order."""
    mesh.calc_loop_triangles()
    corners = np.empty(len(mesh.loop_triangles) * 3, dtype=np.int32)
    mesh.loop_triangles.foreach_get("loops", corners)
    return corners.reshape(-1, 3).astype(np.int64)


def undo():
    """Blender's undo, which in background mode needs a screen in the context."""
    with bpy.context.temp_override(screen=bpy.data.screens[0]):
        bpy.ops.ed.undo()
