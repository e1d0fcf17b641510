# SPDX-License-Identifier: GPL-3.0-or-later
"""textury.analyze: the metrics of the active UV map, every candidate, and the face colours."""

import bpy
import numpy as np
import pytest

from addon.core.uv import distortion
from tests.blender.helpers import load_sample, loop_triangles, select_only, slow_arrays, uv_of


def test_analyse_reports_the_uv_map_the_candidates_and_the_recommendation(scene):
    obj = load_sample("globe")
    select_only(obj)
    assert bpy.ops.textury.map_uv(mapping="CUBE", uv_layer="Boxed") == {"FINISHED"}
    assert bpy.ops.textury.analyze() == {"FINISHED"}
    settings = bpy.context.scene.textury
    lines = settings.analysis_text.splitlines()
    assert settings.analysis_object == obj.name
    assert lines[0].startswith("Surface: not developable") and "positive" in lines[0]
    assert lines[1].startswith(f"UV map '{obj.data.uv_layers.active.name}': L2 stretch")
    for name in ("planar", "cylindrical", "spherical", "cube", "unfold", "atlas (fast)"):
        assert any(line.strip().startswith(f"{name}:") for line in lines), name
    assert lines[-1].startswith("Auto would choose spherical")
    # The numbers are the core's on the same layer.
    arrays = slow_arrays(obj.data)
    expected = distortion.measure(arrays.positions, arrays.corner_vert, arrays.face_start,
                                  uv_of(obj.data, obj.data.uv_layers.active.name),
                                  triangles=loop_triangles(obj.data)).summary()
    assert f"L2 stretch {expected.l2:.3f}" in lines[1]


def test_face_colours_go_into_their_own_attribute_and_nothing_else_changes(scene):
    obj = load_sample("can")
    select_only(obj)
    assert bpy.ops.textury.map_uv(mapping="CYLINDRICAL", uv_layer="Label") == {"FINISHED"}
    mesh = obj.data
    before = {layer.name: uv_of(mesh, layer.name).copy() for layer in mesh.uv_layers}
    assert bpy.ops.textury.analyze(candidates=False, color_faces=True, metric="ANGLE") == {"FINISHED"}
    attribute = mesh.attributes["Textury Distortion"]
    assert attribute.domain == "FACE" and attribute.data_type == "FLOAT_COLOR"
    colours = np.empty(len(mesh.polygons) * 4, dtype=np.float32)
    attribute.data.foreach_get("color", colours)
    arrays = slow_arrays(mesh)
    measured = distortion.measure(arrays.positions, arrays.corner_vert, arrays.face_start,
                                  uv_of(mesh, mesh.uv_layers.active.name), triangles=loop_triangles(mesh))
    np.testing.assert_allclose(colours.reshape(-1, 4), distortion.face_colours(measured, "ANGLE"), atol=1e-6)
    assert mesh.attributes.active_color_name == "Textury Distortion"
    for name, uv in before.items():
        assert uv_of(mesh, name).tobytes() == uv.tobytes()


def test_analyse_refuses_what_it_cannot_measure(scene):
    bpy.ops.object.empty_add()
    assert not bpy.ops.textury.analyze.poll()
    obj = load_sample("crate")
    select_only(obj)
    bpy.context.view_layer.objects.active = obj
    with pytest.raises(RuntimeError, match="has no UV map 'Missing'"):
        bpy.ops.textury.analyze(uv_layer="Missing")
