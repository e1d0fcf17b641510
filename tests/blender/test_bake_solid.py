# SPDX-License-Identifier: GPL-3.0-or-later
"""textury.bake_solid in headless Blender: files, their contents against the kernel, the material."""

import bpy
import numpy as np
import pytest

from addon.core import colour
from addon.core.io import images
from addon.core.texture import bake
from tests.blender.helpers import load_sample, slow_arrays, uv_of


def _kernel_bake(obj, layer, texture, params, resolution):
    """The same bake straight from the core, on arrays read through the slow RNA paths."""
    mesh = obj.data
    mesh.calc_loop_triangles()
    corners = np.array([tuple(t.loops) for t in mesh.loop_triangles])
    arrays = slow_arrays(mesh)
    uv = uv_of(mesh, layer)
    return bake.bake_texture(arrays.positions, arrays.corner_vert[corners], uv[corners], texture, params,
                             resolution)


@pytest.mark.parametrize(("image_format", "suffix"), [("PNG8", ".png"), ("EXR_HALF", ".exr")])
def test_marble_on_the_can_matches_the_kernel(scene, tmp_path, image_format, suffix):
    obj = load_sample("can")
    assert bpy.ops.textury.map_uv(mapping="CYLINDRICAL", uv_layer="Label") == {"FINISHED"}
    result = bpy.ops.textury.bake_solid(texture="MARBLE", uv_layer="Label", resolution=(64, 32), margin=4,
                                        channels={"COLOR", "SPECULAR"}, output_folder=str(tmp_path),
                                        image_format=image_format)
    assert result == {"FINISHED"}
    color_path = tmp_path / f"can_marble_color{suffix}"
    specular_path = tmp_path / f"can_marble_specular{suffix}"
    assert color_path.is_file() and specular_path.is_file()
    assert not list(tmp_path.glob(".*"))  # no temporary file left behind
    expected, _ = _kernel_bake(obj, "Label", "MARBLE", None, (64, 32))
    written = images.read_image(color_path)
    if suffix == ".png":
        np.testing.assert_allclose(colour.linear_to_srgb(written), colour.linear_to_srgb(expected[:, :, :3]),
                                   atol=0.5 / 255 + 1e-6)
    else:
        np.testing.assert_allclose(written, expected[:, :, :3], rtol=1e-3, atol=1e-4)
    np.testing.assert_allclose(images.read_image(specular_path, kind="data")[:, :, 0], expected[:, :, 3],
                               atol=0.5 / 255 + 1e-3)
    # The material shows the colour through the mapped layer, and the data map as Non-Color.
    tree = obj.active_material.node_tree
    color_node, specular_node = tree.nodes["Textury Color"], tree.nodes["Textury Specular"]
    assert color_node.image.colorspace_settings.name == "sRGB"
    assert specular_node.image.colorspace_settings.name == "Non-Color"
    assert tree.nodes["Textury UV"].uv_map == "Label"
    bsdf = next(n for n in tree.nodes if n.type == "BSDF_PRINCIPLED")
    assert bsdf.inputs["Base Color"].links[0].from_node == color_node


def test_texture_parameters_reach_the_kernel(scene, tmp_path):
    obj = load_sample("crate")
    bpy.ops.textury.map_uv(mapping="CUBE", uv_layer="Box")
    operator_params = {"scale": 3.0, "color_a": (1.0, 0.0, 0.0), "color_b": (0.0, 0.0, 1.0)}
    settings = bpy.context.scene.textury
    for key, value in operator_params.items():
        setattr(settings.params.checker, key, value)
    # Call the operator the way the sidebar does: the texture's parameters come from the scene settings.
    result = bpy.ops.textury.bake_solid(texture="CHECKER", uv_layer="Box", resolution=(32, 32),
                                        output_folder=str(tmp_path), image_format="EXR_FLOAT",
                                        params_from_scene=True)
    assert result == {"FINISHED"}
    expected, _ = _kernel_bake(obj, "Box", "CHECKER", operator_params, (32, 32))
    np.testing.assert_array_equal(images.read_image(tmp_path / "crate_checker_color.exr"), expected[:, :, :3])


def test_animated_texture_bakes_an_image_sequence(scene, tmp_path):
    load_sample("sign")
    bpy.context.scene.textury.params.stripes.speed = 5.0
    result = bpy.ops.textury.bake_solid(texture="STRIPES", resolution=(16, 8), animate=True, frame_start=1,
                                        frame_end=3, output_folder=str(tmp_path), params_from_scene=True)
    assert result == {"FINISHED"}
    frames = sorted(tmp_path.glob("sign_stripes_color_*.png"))
    assert [p.name for p in frames] == [f"sign_stripes_color_{f:04d}.png" for f in (1, 2, 3)]
    first, second = (images.read_image(p) for p in frames[:2])
    assert not np.array_equal(first, second)


def test_bad_requests_are_refused_and_write_nothing(scene, tmp_path):
    obj = load_sample("can")
    with pytest.raises(RuntimeError, match="no UV map 'Missing'"):
        bpy.ops.textury.bake_solid(uv_layer="Missing", resolution=(16, 16), output_folder=str(tmp_path))
    with pytest.raises(RuntimeError, match="at least one channel"):
        bpy.ops.textury.bake_solid(channels=set(), resolution=(16, 16), output_folder=str(tmp_path))
    obj.data.vertices[0].co = (float("nan"), 0, 0)
    with pytest.raises(RuntimeError, match="NaN"):
        bpy.ops.textury.bake_solid(resolution=(16, 16), output_folder=str(tmp_path))
    assert list(tmp_path.iterdir()) == []
