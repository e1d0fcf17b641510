# SPDX-License-Identifier: GPL-3.0-or-later
"""textury.map_uv and textury.solid_coords in headless Blender."""

import bpy
import numpy as np
import pytest

from addon.core.errors import MeshError
from addon.core.uv import mapping
from tests.blender.helpers import (
    SAMPLES,
    load_sample,
    loop_triangles,
    map_selected_faces,
    select_only,
    slow_arrays,
    undo,
    uv_of,
)


@pytest.mark.parametrize("kind", mapping.MAPPINGS)
def test_operator_matches_core_function(scene, kind):
    obj = load_sample("can")
    assert bpy.ops.textury.map_uv(mapping=kind, uv_layer="Mapped") == {"FINISHED"}
    # The operator lays faces out on the triangles Blender draws them with (the can's lids are n-gons):
    # so does the core function here, given the same.
    arrays = slow_arrays(obj.data)
    arrays.cache_triangles(loop_triangles(obj.data))
    expected, _ = mapping.map_mesh(arrays, mapping.MappingOptions(mapping=kind))
    np.testing.assert_allclose(uv_of(obj.data, "Mapped"), expected, atol=1e-6)


def test_writes_only_the_named_layer(scene):
    obj = load_sample("globe")
    mesh = obj.data
    mesh.uv_layers.new(name="Second")
    mesh.uv_layers["Second"].data.foreach_set("uv", np.random.default_rng(3).random(len(mesh.loops) * 2))
    before = {layer.name: uv_of(mesh, layer.name).copy() for layer in mesh.uv_layers}
    active = mesh.uv_layers.active.name
    assert bpy.ops.textury.map_uv(mapping="SPHERICAL", uv_layer="Globe") == {"FINISHED"}
    for name, uv in before.items():
        assert uv_of(mesh, name).tobytes() == uv.tobytes(), name
    assert mesh.uv_layers.active.name == active
    assert np.isfinite(uv_of(mesh, "Globe")).all()


def test_empty_layer_name_writes_the_active_layer(scene):
    obj = load_sample("sign")
    name = obj.data.uv_layers.active.name
    assert bpy.ops.textury.map_uv(mapping="PLANAR") == {"FINISHED"}
    assert [layer.name for layer in obj.data.uv_layers] == [name]
    np.testing.assert_allclose(np.sort(np.unique(uv_of(obj.data, name))), [0.0, 1.0])


def test_multiple_objects(scene):
    can, globe = load_sample("can"), load_sample("globe")
    select_only(can, globe)
    assert bpy.ops.textury.map_uv(mapping="CYLINDRICAL", uv_layer="Both") == {"FINISHED"}
    for obj in (can, globe):
        uv = uv_of(obj.data, "Both")
        assert np.isfinite(uv).all() and uv.max() > 0.5


def test_edit_mode_maps_only_selected_faces(scene):
    obj = load_sample("crate")
    selected = np.zeros(len(obj.data.polygons), dtype=bool)
    selected[[0, 2]] = True
    original, uv, corner_selected = map_selected_faces(obj, selected, mapping="PLANAR", axis="X")
    assert uv[~corner_selected].tobytes() == original[~corner_selected].tobytes()
    assert not np.allclose(uv[corner_selected], original[corner_selected])
    # The selected faces alone define the bounds: together they span the whole window.
    np.testing.assert_allclose(uv[corner_selected].min(axis=0), [0, 0], atol=1e-6)
    np.testing.assert_allclose(uv[corner_selected].max(axis=0), [1, 1], atol=1e-6)


def test_undo_restores_previous_uvs(scene):
    obj = load_sample("globe")
    before = uv_of(obj.data, "UVMap").copy()
    bpy.ops.ed.undo_push(message="before mapping")
    assert bpy.ops.textury.map_uv(mapping="SPHERICAL", uv_layer="UVMap", mirror_u=True) == {"FINISHED"}
    # In a window Blender pushes the step of an UNDO operator itself; in background mode it does not, so
    # the test pushes it, as the window manager would, and then undoes it.
    bpy.ops.ed.undo_push(message="Texture Mapping")
    assert not np.array_equal(uv_of(bpy.data.objects["globe"].data, "UVMap"), before)
    undo()
    np.testing.assert_array_equal(uv_of(bpy.data.objects["globe"].data, "UVMap"), before)


@pytest.mark.parametrize("kind", ["CYLINDRICAL", "UNFOLD", "ATLAS", "AUTO"])
def test_bad_input_is_reported_and_changes_nothing(scene, kind):
    empty_mesh = bpy.data.meshes.new("Nothing")
    empty = bpy.data.objects.new("Empty Mesh", empty_mesh)
    scene.collection.objects.link(empty)
    select_only(empty)
    with pytest.raises(RuntimeError, match="'Empty Mesh' has no faces"):
        bpy.ops.textury.map_uv(mapping=kind, uv_layer="New")
    assert "New" not in empty_mesh.uv_layers
    with pytest.raises(RuntimeError, match="has no faces"):
        bpy.ops.textury.analyze()

    obj = load_sample("can")
    before = uv_of(obj.data, "UVMap").copy()
    obj.data.vertices[0].co = (float("nan"), 0.0, 0.0)
    with pytest.raises(RuntimeError, match="NaN"):
        bpy.ops.textury.map_uv(mapping=kind, uv_layer="UVMap")
    assert uv_of(obj.data, "UVMap").tobytes() == before.tobytes()
    with pytest.raises(RuntimeError, match="NaN"):
        bpy.ops.textury.analyze()

    with pytest.raises(RuntimeError, match="Blender's own attribute names"):
        bpy.ops.textury.map_uv(uv_layer="position")

    with pytest.raises(RuntimeError, match="does not exist"):
        load_sample("sign")
        bpy.ops.textury.map_uv(mapping="PLANAR", image=str(SAMPLES / "missing.png"))


def test_non_mesh_selection_is_refused_by_poll(scene):
    camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    scene.collection.objects.link(camera)
    select_only(camera)
    assert not bpy.ops.textury.map_uv.poll()
    with pytest.raises(RuntimeError, match="Select a mesh object"):
        bpy.ops.textury.map_uv()


@pytest.mark.parametrize(("wrap", "extension"), [("REPEAT", "REPEAT"), ("CLAMP", "EXTEND"), ("MIRROR", "MIRROR")])
def test_image_material_reads_the_mapped_layer(scene, wrap, extension):
    obj = load_sample("can")
    grid = str(SAMPLES / "uv_grid.png")
    assert bpy.ops.textury.map_uv(mapping="CYLINDRICAL", uv_layer="Label", image=grid, wrap=wrap) == {"FINISHED"}
    tree = obj.active_material.node_tree
    texture, uv_node = tree.nodes["Textury Image"], tree.nodes["Textury UV"]
    assert texture.extension == extension
    assert uv_node.uv_map == "Label"
    assert texture.inputs["Vector"].links[0].from_node == uv_node
    bsdf = next(n for n in tree.nodes if n.type == "BSDF_PRINCIPLED")
    assert bsdf.inputs["Base Color"].links[0].from_node == texture
    # A second run reuses Textury's nodes instead of piling up new ones.
    count = len(tree.nodes)
    bpy.ops.textury.map_uv(mapping="CYLINDRICAL", uv_layer="Label", image=grid, wrap=wrap)
    assert len(tree.nodes) == count


def test_solid_coords_attribute(scene):
    obj = load_sample("crate")
    assert bpy.ops.textury.solid_coords(attribute="Solid") == {"FINISHED"}
    attribute = obj.data.attributes["Solid"]
    assert (attribute.domain, attribute.data_type) == ("CORNER", "FLOAT_VECTOR")
    values = np.empty(len(obj.data.loops) * 3, dtype=np.float32)
    attribute.data.foreach_get("vector", values)
    arrays = slow_arrays(obj.data)
    corner_position = arrays.positions[arrays.corner_vert]
    lo, hi = corner_position.min(axis=0), corner_position.max(axis=0)
    np.testing.assert_allclose(values.reshape(-1, 3), (corner_position - lo) / (hi - lo), atol=1e-6)
    with pytest.raises(RuntimeError, match="another kind"):
        bpy.ops.textury.solid_coords(attribute="UVMap")


@pytest.mark.parametrize(
    ("sample", "kind"),
    [("globe", "SPHERICAL"), ("globe_ico", "SPHERICAL"), ("can", "CYLINDRICAL"), ("ring", "CYLINDRICAL"),
     ("lamp_shade", "CYLINDRICAL")],
)
def test_samples_map_finite_and_continuous(scene, sample, kind):
    obj = load_sample(sample)
    assert bpy.ops.textury.map_uv(mapping=kind, uv_layer="Mapped") == {"FINISHED"}
    arrays = slow_arrays(obj.data)
    uv = uv_of(obj.data, "Mapped").astype(np.float64)
    assert np.isfinite(uv).all()
    side_face = np.abs(arrays.face_normals[:, 2]) < mapping.CAP_NORMAL_MIN if kind == "CYLINDRICAL" else \
        np.ones(arrays.n_faces, dtype=bool)
    u = np.where(np.repeat(side_face, arrays.face_size()), uv[:, 0], np.nan)
    u_range = np.fmax.reduceat(u, arrays.face_start) - np.fmin.reduceat(u, arrays.face_start)
    assert np.nanmax(u_range) <= 0.5
    # Seam faces wind like their neighbours: with the documented (mirrored) u, every outward side face
    # has negative signed UV area; the torus' inner half faces the axis and winds the other way.
    area = _signed_area(uv, arrays.face_start)
    radial = arrays.positions[arrays.corner_vert][:, :2]
    centre_out = np.add.reduceat(np.einsum("ij,ij->i", radial, np.repeat(arrays.face_normals[:, :2],
                                                                          arrays.face_size(), axis=0)),
                                 arrays.face_start) > 0
    checked = side_face & (np.abs(area) > 1e-9)
    np.testing.assert_array_equal(np.sign(area[checked]), np.where(centre_out[checked], -1.0, 1.0))


def _signed_area(uv, face_start):
    n = uv.shape[0]
    sizes = np.diff(np.append(face_start, n))
    following = np.arange(1, n + 1)
    following[face_start + sizes - 1] = face_start
    return 0.5 * np.add.reduceat(uv[:, 0] * uv[following, 1] - uv[following, 0] * uv[:, 1], face_start)


def test_a_mesh_deleted_while_a_job_computes_is_an_error_not_a_crash(scene):
    from addon.blender import uvmap

    obj = load_sample("can")
    options = mapping.MappingOptions(mapping="CYLINDRICAL")
    jobs = uvmap.plan_mapping([obj], options, "Late")
    computed = uvmap.compute_mapping(jobs, uvmap.Compute(options))  # what a worker thread does
    mesh = obj.data
    bpy.data.objects.remove(obj)
    bpy.data.meshes.remove(mesh)
    with pytest.raises(MeshError, match="is gone; nothing was written"):
        uvmap.write_mapping(jobs, computed)
