# SPDX-License-Identifier: GPL-3.0-or-later
"""Normal maps against Blender itself: Textury's bakes (textury.bake_solid with Normal, textury.bake_bump)
compared texel by texel with Cycles' NORMAL bake of the Bump node fed by the same height."""

import math

import bpy
import numpy as np
import pytest

from addon.core.io import images
from addon.core.texture import bump
from tests.blender.helpers import load_sample, select_only

SIZE = 128
DISTANCE = 0.05


def _interior(mask, rings=2):
    """``mask`` without its outer ``rings`` of texels: island borders are where two bakers may differ in
    which texels they cover, not in what they put there."""
    inner = mask.copy()
    inner[[0, -1]] = inner[:, [0, -1]] = False  # an island reaching the image's edge has its border there
    for _ in range(rings):
        shrunk = inner.copy()
        shrunk[1:] &= inner[:-1]
        shrunk[:-1] &= inner[1:]
        shrunk[:, 1:] &= inner[:, :-1]
        shrunk[:, :-1] &= inner[:, 1:]
        inner = shrunk
    return inner


def _material_with_height(obj, name, height_socket_of, distance=DISTANCE):
    """A material whose Principled BSDF's Normal is a Bump node (``distance``, Strength 1) fed by
    ``height_socket_of(tree)``; it becomes the object's only material."""
    material = bpy.data.materials.new(name)
    if material.node_tree is None:
        material.use_nodes = True
    tree = material.node_tree
    tree.nodes.clear()
    bump_node = tree.nodes.new("ShaderNodeBump")
    bump_node.inputs["Distance"].default_value = distance
    bsdf = tree.nodes.new("ShaderNodeBsdfPrincipled")
    output = tree.nodes.new("ShaderNodeOutputMaterial")
    tree.links.new(height_socket_of(tree), bump_node.inputs["Height"])
    tree.links.new(bump_node.outputs["Normal"], bsdf.inputs["Normal"])
    tree.links.new(bsdf.outputs["BSDF"], output.inputs["Surface"])
    obj.data.materials.clear()
    obj.data.materials.append(material)
    return tree


def _marble_height_nodes(frequency):
    """Marble with strength 0 and sharpness 1 rebuilt from Blender nodes: 0.5 + 0.5 sin(2 pi f x), x the
    object coordinate (Texture Coordinate -> Separate XYZ -> Math)."""
    def build(tree):
        coordinates = tree.nodes.new("ShaderNodeTexCoord")
        separate = tree.nodes.new("ShaderNodeSeparateXYZ")
        phase = tree.nodes.new("ShaderNodeMath")
        phase.operation = "MULTIPLY"
        phase.inputs[1].default_value = 2 * math.pi * frequency
        sine = tree.nodes.new("ShaderNodeMath")
        sine.operation = "SINE"
        profile = tree.nodes.new("ShaderNodeMath")
        profile.operation = "MULTIPLY_ADD"
        profile.inputs[1].default_value = 0.5
        profile.inputs[2].default_value = 0.5
        tree.links.new(coordinates.outputs["Object"], separate.inputs[0])
        tree.links.new(separate.outputs[0], phase.inputs[0])
        tree.links.new(phase.outputs[0], sine.inputs[0])
        tree.links.new(sine.outputs[0], profile.inputs[0])
        return profile.outputs[0]
    return build


def _image_height_nodes(path, layer):
    """The height image read through the UV map ``layer`` (Non-Color, Linear, Repeat)."""
    def build(tree):
        uv = tree.nodes.new("ShaderNodeUVMap")
        uv.uv_map = layer
        texture = tree.nodes.new("ShaderNodeTexImage")
        texture.image = bpy.data.images.load(str(path), check_existing=True)
        texture.image.colorspace_settings.name = "Non-Color"
        texture.interpolation = "Linear"
        texture.extension = "REPEAT"
        tree.links.new(uv.outputs["UV"], texture.inputs["Vector"])
        return texture.outputs["Color"]
    return build


def _cycles_normal_bake(obj, layer, space):
    """Cycles' NORMAL bake of the object's material, 1 sample, no margin: ``returns (colours (S, S, 3),
    covered (S, S))`` (an alpha-0 pre-fill shows which texels the bake reached)."""
    scene = bpy.context.scene
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = 1
    target = bpy.data.images.new("Cycles Normal", SIZE, SIZE, float_buffer=True, alpha=True)
    target.pixels.foreach_set(np.zeros(SIZE * SIZE * 4, dtype=np.float32))
    tree = obj.active_material.node_tree
    node = tree.nodes.new("ShaderNodeTexImage")
    node.image = target
    tree.nodes.active = node
    obj.data.uv_layers.active = obj.data.uv_layers[layer]  # Cycles takes tangents from the active UV map
    select_only(obj)
    assert bpy.ops.object.bake(type="NORMAL", normal_space=space, margin=0, use_clear=False,
                               uv_layer=layer) == {"FINISHED"}
    pixels = np.empty(SIZE * SIZE * 4, dtype=np.float32)
    target.pixels.foreach_get(pixels)
    pixels = pixels.reshape(SIZE, SIZE, 4)
    tree.nodes.remove(node)
    return pixels[:, :, :3], pixels[:, :, 3] > 0


def _angles(ours_path, reference, reached, green="OPENGL"):
    ours = images.read_image(ours_path, kind="data")[:, :, :3]
    inner = _interior(reached & (np.abs(ours).sum(axis=2) > 0))
    assert inner.sum() > 0.2 * SIZE * SIZE
    a, b = bump.decode(ours[inner], green), bump.decode(reference[inner])
    return np.degrees(np.arccos(np.clip(np.einsum("ij,ij->i", a, b), -1.0, 1.0))), b


def _plane():
    bpy.ops.mesh.primitive_plane_add(size=2.0)
    obj = bpy.context.active_object
    obj.name = "Plane"
    return obj


def _mirrored_plane():
    """Two quads side by side; the right one's UVs mirrored in u (an island flipped, as on a symmetric
    character's second half)."""
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=2, y_subdivisions=1, size=2.0)
    obj = bpy.context.active_object
    obj.name = "Mirrored"
    layer = obj.data.uv_layers.active
    for polygon in obj.data.polygons:
        right = obj.data.polygons[polygon.index].center.x > 0
        for loop in polygon.loop_indices:
            x, y = obj.data.vertices[obj.data.loops[loop].vertex_index].co[:2]
            layer.data[loop].uv = ((1.0 - x) / 2 * 0.98 + 0.01 if right else (x + 1) / 2 * 0.98 + 0.01,
                                   (y + 1) / 2 * 0.98 + 0.01)
    return obj


def _cylinder():
    """Blender's cylinder: quads round the side and 32-gon caps (calc_tangents refuses n-gons)."""
    bpy.ops.mesh.primitive_cylinder_add(vertices=32)
    obj = bpy.context.active_object
    obj.name = "Cylinder"
    return obj


def _custom_normals():
    """The globe shaded smooth with custom normals leaning off the surface (as a baked-down asset's are)
    and, on a smooth cylinder, edges marked sharp round the caps: Blender's corner normals, not the
    faces', are what both bakers shade with."""
    obj = load_sample("globe")
    mesh = obj.data
    mesh.shade_smooth()
    leaning = [tuple(np.array(v.co) / np.linalg.norm(v.co) * 0.8 + np.array([0.3, 0.1, 0.0])) for v in mesh.vertices]
    mesh.normals_split_custom_set_from_vertices([tuple(n / np.linalg.norm(n)) for n in map(np.array, leaning)])
    corner = np.array([tuple(c.vector) for c in mesh.corner_normals])
    face = np.repeat(np.array([tuple(p.normal) for p in mesh.polygons]), [p.loop_total for p in mesh.polygons], 0)
    assert np.degrees(np.arccos(np.clip((corner * face).sum(1), -1, 1))).mean() > 10  # the custom normals count
    return obj


def _sharp_cylinder():
    obj = _cylinder()
    mesh = obj.data
    mesh.shade_smooth()
    for edge in mesh.edges:
        z = [mesh.vertices[index].co.z for index in edge.vertices]
        edge.use_edge_sharp = abs(z[0] - z[1]) < 1e-6  # the rims: the side stays smooth, the caps flat
    return obj


MESHES = {"plane": _plane, "custom": _custom_normals, "sharp": _sharp_cylinder,
          "globe": lambda: load_sample("globe"), "can": lambda: load_sample("can"),
          "mirrored": _mirrored_plane, "cylinder": _cylinder}


def _set_marble(frequency):
    marble = bpy.context.scene.textury.params.marble
    marble.strength, marble.sharpness, marble.frequency = 0.0, 1.0, frequency


def _height_image(path, side=256):
    rows, columns = np.mgrid[0:side, 0:side]
    u, v = (columns + 0.5) / side, (rows + 0.5) / side
    height = 0.5 + 0.25 * np.sin(2 * np.pi * 3 * u) * np.sin(2 * np.pi * 2 * v)
    images.write_image(path, height[:, :, None].astype(np.float32), kind="data", bits="float")
    return path


@pytest.mark.parametrize(("mesh", "scale", "space"), [
    ("plane", 1.0, "TANGENT"), ("globe", 1.0, "TANGENT"), ("can", 1.0, "TANGENT"), ("can", -1.0, "TANGENT"),
    ("can", -1.0, "OBJECT"), ("mirrored", 1.0, "TANGENT"), ("cylinder", 1.0, "TANGENT"), ("globe", 1.0, "OBJECT"),
    ("custom", 1.0, "TANGENT"), ("sharp", 1.0, "TANGENT"),
])
@pytest.mark.parametrize("source", ["solid", "image"])
def test_normal_maps_agree_with_cycles_bakes_of_the_bump_node(scene, tmp_path, mesh, scale, space, source):
    obj = MESHES[mesh]()
    obj.scale.x = scale  # -1: a mirrored object (negative scale)
    layer = obj.data.uv_layers.active.name
    common = {"uv_layer": layer, "resolution": (SIZE, SIZE), "margin": 0, "output_folder": str(tmp_path),
              "image_format": "EXR_FLOAT", "bump_distance": DISTANCE, "normal_space": space}
    if source == "solid":
        _set_marble(1.0)
        assert bpy.ops.textury.bake_solid(texture="MARBLE", channels={"NORMAL"}, params_from_scene=True,
                                          **common) == {"FINISHED"}
        ours = tmp_path / f"{obj.name}_marble_normal.exr"
        _material_with_height(obj, "Reference", _marble_height_nodes(1.0))
    else:
        height = _height_image(tmp_path / "height.exr")
        assert bpy.ops.textury.bake_bump(height_image=str(height), **common) == {"FINISHED"}
        ours = tmp_path / f"{obj.name}_height_normal.exr"
        _material_with_height(obj, "Reference", _image_height_nodes(height, layer))
    reference, reached = _cycles_normal_bake(obj, layer, space)
    angles, normals = _angles(ours, reference, reached)
    assert angles.mean() < 0.5 and np.percentile(angles, 99) < 2.0
    tilt = np.degrees(np.arccos(np.clip(normals[:, 2], -1, 1)))
    if space == "TANGENT":  # the bump is there to be seen: a flat map would not pass by luck
        assert tilt.mean() > 1.0


@pytest.mark.parametrize("along", ["u", "v"])
def test_height_ramps_have_cycles_sign_and_axis(scene, tmp_path, along):
    """h = u and h = v on a plane: the same colours as Cycles; with green flipped, or the ramp turned by 90
    degrees, they would not be."""
    obj = _plane()
    side = 256
    ramp = (np.arange(side) + 0.5) / side
    height = np.tile(ramp, (side, 1)) if along == "u" else np.tile(ramp[:, None], (1, side))
    path = tmp_path / f"ramp_{along}.exr"
    images.write_image(path, height[:, :, None].astype(np.float32), kind="data", bits="float")
    assert bpy.ops.textury.bake_bump(height_image=str(path), uv_layer="UVMap", resolution=(SIZE, SIZE), margin=0,
                                     output_folder=str(tmp_path), image_format="EXR_FLOAT",
                                     bump_distance=0.5) == {"FINISHED"}
    _material_with_height(obj, "Ramp", _image_height_nodes(path, "UVMap"), distance=0.5)
    reference, reached = _cycles_normal_bake(obj, "UVMap", "TANGENT")
    ours = tmp_path / f"Plane_ramp_{along}_normal.exr"
    angles, normals = _angles(ours, reference, reached)
    assert angles.mean() < 0.5
    # The ramp tilts the normal towards -u (red below 0.5) or -v (green below 0.5), by atan(0.5 / 2).
    component = 0 if along == "u" else 1
    assert np.median(normals[:, component]) == pytest.approx(-math.sin(math.atan(0.25)), abs=0.01)
    flipped, _ = _angles(ours, reference, reached, green="DIRECTX")
    assert (flipped.mean() > 10.0) == (along == "v")


def test_the_material_decodes_the_map_through_a_normal_map_node(scene, tmp_path):
    obj = load_sample("globe")
    layer = obj.data.uv_layers.active.name
    assert bpy.ops.textury.bake_solid(texture="MARBLE", uv_layer=layer, resolution=(32, 32), margin=2,
                                      channels={"COLOR", "HEIGHT", "NORMAL"}, output_folder=str(tmp_path),
                                      normal_green="DIRECTX") == {"FINISHED"}
    for name in ("globe_marble_color.png", "globe_marble_height.png", "globe_marble_normal_dx.png"):
        assert (tmp_path / name).is_file()
    tree = obj.active_material.node_tree
    bsdf = next(n for n in tree.nodes if n.type == "BSDF_PRINCIPLED")
    normal_map = bsdf.inputs["Normal"].links[0].from_node
    assert normal_map.type == "NORMAL_MAP" and normal_map.space == "TANGENT" and normal_map.uv_map == layer
    image_node = tree.nodes["Textury Normal"]
    assert image_node.image.colorspace_settings.name == "Non-Color"
    # DirectX: green comes back up (1 - g) before the node that expects OpenGL.
    flip = tree.nodes["Textury Flip Green"]
    assert flip.operation == "SUBTRACT" and flip.inputs[0].default_value == 1.0
    assert normal_map.inputs["Color"].links[0].from_node.name == "Textury Join Normal"
    assert tree.nodes["Textury Height"].image.colorspace_settings.name == "Non-Color"
    assert not tree.nodes["Textury Height"].outputs["Color"].links  # a height map is for engines: not wired
    # Baked again in OpenGL and object space: the flip is gone, the node's space follows.
    assert bpy.ops.textury.bake_solid(texture="MARBLE", uv_layer=layer, resolution=(32, 32), margin=2,
                                      channels={"NORMAL"}, output_folder=str(tmp_path),
                                      normal_space="OBJECT") == {"FINISHED"}
    assert "Textury Flip Green" not in tree.nodes
    assert tree.nodes["Textury Normal Map"].space == "OBJECT"
    assert tree.nodes["Textury Normal Map"].inputs["Color"].links[0].from_node == tree.nodes["Textury Normal"]


def test_the_height_file_is_the_textures_height(scene, tmp_path):
    obj = _plane()
    _set_marble(0.5)
    assert bpy.ops.textury.bake_solid(texture="MARBLE", uv_layer="UVMap", resolution=(32, 32), margin=0,
                                      channels={"HEIGHT"}, output_folder=str(tmp_path), image_format="EXR_FLOAT",
                                      params_from_scene=True) == {"FINISHED"}
    height = images.read_image(tmp_path / "Plane_marble_height.exr", kind="data")[:, :, 0]
    x = -1.0 + 2.0 * (np.arange(32) + 0.5) / 32  # the plane spans [-1, 1]; u runs with x
    np.testing.assert_allclose(height[16], 0.5 + 0.5 * np.sin(2 * np.pi * 0.5 * x), atol=1e-5)
    assert obj.active_material is not None


@pytest.mark.parametrize(("make", "message"), [
    (lambda path: path, "does not exist"),
    (lambda path: (path.write_bytes(b"\x89PNG\r\n\x1a\n broken"), path)[1], "could not be read|not an image"),
    (lambda path: images.write_image(path, np.zeros((4, 4, 2), np.float32), kind="data"), "2 channels"),
    (lambda path: images.write_image(path, np.zeros((4, 4, 4), np.float32), kind="data"), "4 channels"),
])
def test_bad_height_images_are_refused_by_name(scene, tmp_path, capsys, make, message):
    obj = _plane()
    path = make(tmp_path / "height.png")
    out = tmp_path / "out"
    with pytest.raises(RuntimeError, match=message) as raised:
        bpy.ops.textury.bake_bump(height_image=str(path), uv_layer="UVMap", resolution=(16, 16),
                                  output_folder=str(out))
    assert "height.png" in str(raised.value)
    assert not out.exists() or not list(out.iterdir())
    assert "Textury Normal" not in (obj.active_material.node_tree.nodes if obj.active_material else ())


def test_a_height_image_with_an_absurd_size_is_refused_before_it_is_read(scene, tmp_path, monkeypatch):
    from addon.core.texture import bake  # noqa: PLC0415

    _plane()
    path = images.write_image(tmp_path / "big.png", np.zeros((64, 64, 1), np.float32), kind="data")
    monkeypatch.setattr(bake, "MAX_SIDE", 32)  # a 64 x 64 file stands for one larger than any bake
    with pytest.raises(RuntimeError, match="64 x 64 texels"):
        bpy.ops.textury.bake_bump(height_image=str(path), uv_layer="UVMap", resolution=(16, 16),
                                  output_folder=str(tmp_path / "out"))


def test_the_normal_map_is_the_last_bake_previewed(scene, tmp_path):
    _plane()
    path = images.write_image(tmp_path / "flat.png", np.full((8, 8, 1), 0.5, np.float32), kind="data")
    assert bpy.ops.textury.bake_bump(height_image=str(path), uv_layer="UVMap", resolution=(16, 16),
                                     output_folder=str(tmp_path)) == {"FINISHED"}
    shown = bpy.data.images[bpy.context.scene.textury.last_image]
    assert shown.filepath.endswith("Plane_flat_normal.png") and shown.colorspace_settings.name == "Non-Color"
    pixels = np.empty(16 * 16 * 4, dtype=np.float32)
    shown.pixels.foreach_get(pixels)
    np.testing.assert_allclose(pixels.reshape(-1, 4)[:, :3], np.tile([0.5, 0.5, 1.0], (256, 1)), atol=1 / 255)


def test_bad_bump_settings_are_refused(scene, tmp_path):
    _plane()
    with pytest.raises(RuntimeError, match="bump distance"):
        bpy.ops.textury.bake_solid(texture="MARBLE", uv_layer="UVMap", resolution=(16, 16), channels={"NORMAL"},
                                   output_folder=str(tmp_path), bump_distance=-1.0)
    assert not list(tmp_path.iterdir())


def _render_plane(obj, size=32):
    """A top view of the plane lit by a sun from +X at 45 degrees: ``returns (size, size)`` brightness."""
    scene = bpy.context.scene
    camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    camera.data.type = "ORTHO"
    camera.data.ortho_scale = 2.0
    camera.location = (0.0, 0.0, 5.0)
    scene.collection.objects.link(camera)
    scene.camera = camera
    sun = bpy.data.objects.new("Sun", bpy.data.lights.new("Sun", "SUN"))
    sun.rotation_euler = (0.0, math.radians(45), 0.0)  # light arrives from +X, 45 degrees up
    sun.data.energy = 3.0
    scene.collection.objects.link(sun)
    scene.world = bpy.data.worlds.new("Black")
    scene.world.color = (0.0, 0.0, 0.0)
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = 4
    scene.cycles.use_denoising = False
    scene.render.resolution_x = scene.render.resolution_y = size
    scene.render.resolution_percentage = 100
    scene.view_settings.view_transform = "Standard"
    bpy.ops.render.render()
    pixels = _render_pixels(scene)
    bpy.data.objects.remove(camera)
    bpy.data.objects.remove(sun)
    return pixels


def _render_pixels(scene):
    """The last render's pixels, through a file (the Render Result has no pixel access headless)."""
    import tempfile  # noqa: PLC0415

    with tempfile.TemporaryDirectory() as folder:
        path = f"{folder}/render.exr"
        scene.render.image_settings.file_format = "OPEN_EXR"
        bpy.data.images["Render Result"].save_render(path)
        return images.read_image(path, kind="data")[:, :, :3].mean(axis=2)


def test_the_wired_normal_map_renders_like_the_bump_node_and_lights_the_sunny_side(scene, tmp_path):
    """Cycles renders of the plane: through Textury's normal map (as the bake wired it) and through the
    Bump node on the same height image agree; slopes facing the sun are the bright ones."""
    obj = _plane()
    side = 256
    columns = (np.arange(side) + 0.5) / side
    height = np.tile(0.5 + 0.5 * np.sin(2 * np.pi * 2 * columns), (side, 1))  # two ridges along x
    path = tmp_path / "ridges.exr"
    images.write_image(path, height[:, :, None].astype(np.float32), kind="data", bits="float")
    assert bpy.ops.textury.bake_bump(height_image=str(path), uv_layer="UVMap", resolution=(128, 128), margin=4,
                                     output_folder=str(tmp_path), image_format="PNG16",
                                     bump_distance=0.2) == {"FINISHED"}
    # 128 pixels: Blender 4.2's Bump node differentiates over a whole pixel's footprint (later versions
    # over a tenth of it), so a coarse render would bias the reference, not Textury's map.
    ours = _render_plane(obj, 128)
    _material_with_height(obj, "Reference", _image_height_nodes(path, "UVMap"), distance=0.2)
    reference = _render_plane(obj, 128)
    inner = (slice(8, -8), slice(8, -8))
    assert np.abs(ours[inner] - reference[inner]).mean() < 0.02 * reference[inner].mean()
    # Along x the slope of h is cos(2 pi 2 x'): where it falls (the surface leans towards +X) the normal
    # tilts to the sun and the plane is brighter than where it rises.
    x = (np.arange(128) + 0.5) / 128
    falling = np.cos(2 * np.pi * 2 * x) < -0.5
    rising = np.cos(2 * np.pi * 2 * x) > 0.5
    profile = ours[8:-8].mean(axis=0)
    assert profile[falling].mean() > 1.3 * profile[rising].mean()


def test_a_height_image_larger_than_the_memory_free_is_refused_before_it_is_read(scene, tmp_path, monkeypatch):
    from addon.core.texture import bake  # noqa: PLC0415

    _plane()
    path = images.write_image(tmp_path / "tall.png", np.zeros((4096, 4096, 1), np.float32), kind="data")
    # 600 MiB free: enough for the bake itself, not for a 4096 x 4096 height image and its slopes (0.8 GiB).
    monkeypatch.setattr(bake, "available_memory", lambda: 600 << 20)
    with pytest.raises(RuntimeError, match="4096 x 4096 texels"):
        bpy.ops.textury.bake_bump(height_image=str(path), uv_layer="UVMap", resolution=(16, 16),
                                  output_folder=str(tmp_path / "out"))
