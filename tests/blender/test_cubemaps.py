# SPDX-License-Identifier: GPL-3.0-or-later
"""textury.build_cubemap against Blender itself: the face table read back from renders of a World that
paints every direction, the equirectangular map against Cycles' own panoramic camera, the mirror
material against a Cycles mirror sphere, the scene given back as it was, staleness."""

import math

import bpy
import numpy as np
import pytest

from addon.blender import cubemap, panels
from addon.core.io import images
from addon.core.texture import envmap
from tests.blender.helpers import select_only


def _world(scene, colour_of):
    world = bpy.data.worlds.new("Test World")
    scene.world = world
    if world.node_tree is None:
        world.use_nodes = True
    tree = world.node_tree
    tree.nodes.clear()
    background = tree.nodes.new("ShaderNodeBackground")
    output = tree.nodes.new("ShaderNodeOutputWorld")
    tree.links.new(colour_of(tree), background.inputs["Color"])
    tree.links.new(background.outputs["Background"], output.inputs["Surface"])
    # No importance map of the World: Cycles would bake one (seconds) before every render, and nothing here
    # is lit by the World but through a camera ray or a perfect mirror.
    world.cycles.sampling_method = "NONE"
    return world


def _direction_colour(tree):
    """The World's colour is its view direction: (d + 1) / 2 (Generated coordinates of the World)."""
    coordinates = tree.nodes.new("ShaderNodeTexCoord")
    encode = tree.nodes.new("ShaderNodeVectorMath")
    encode.operation = "MULTIPLY_ADD"
    encode.inputs[1].default_value = encode.inputs[2].default_value = (0.5, 0.5, 0.5)
    tree.links.new(coordinates.outputs["Generated"], encode.inputs[0])
    return encode.outputs[0]


def _sky_colour(tree):
    """A procedural sky: noise blended with the direction's colour."""
    coordinates = tree.nodes.new("ShaderNodeTexCoord")
    noise = tree.nodes.new("ShaderNodeTexNoise")
    noise.inputs["Scale"].default_value = 3.0
    mix = tree.nodes.new("ShaderNodeMix")
    mix.data_type = "RGBA"
    mix.inputs["Factor"].default_value = 0.5
    tree.links.new(coordinates.outputs["Generated"], noise.inputs["Vector"])
    tree.links.new(noise.outputs["Color"], mix.inputs[6])
    tree.links.new(coordinates.outputs["Generated"], mix.inputs[7])
    return mix.outputs[2]


def _cycles(scene, samples, filter_width=1.5):
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = samples
    scene.cycles.filter_width = filter_width
    scene.cycles.use_denoising = False


def _emissive_sphere(location, colour, radius=0.8):
    bpy.ops.mesh.primitive_uv_sphere_add(radius=radius, location=location)
    obj = bpy.context.active_object
    material = bpy.data.materials.new(f"Glow {obj.name}")
    if material.node_tree is None:
        material.use_nodes = True
    tree = material.node_tree
    tree.nodes.clear()
    emission = tree.nodes.new("ShaderNodeEmission")
    emission.inputs["Color"].default_value = (*colour, 1.0)
    output = tree.nodes.new("ShaderNodeOutputMaterial")
    tree.links.new(emission.outputs["Emission"], output.inputs["Surface"])
    obj.data.materials.append(material)
    return obj


def _read_face(path):
    return images.read_image(path, kind="data")[::-1, :, :3]  # rows top first, as the faces are kept


def test_each_face_looks_where_the_face_table_says(scene, tmp_path):
    """Rendered inside a World coloured by direction, every texel of every face decodes to the direction
    cube_direction gives it, within a tenth of a texel; a mirrored or swapped face would be off by many."""
    _world(scene, _direction_colour)
    _cycles(scene, 1, filter_width=0.01)  # a point sample at each pixel's centre
    size = 16
    assert bpy.ops.textury.build_cubemap(center="CURSOR", resolution=size, output_folder=str(tmp_path),
                                         image_format="EXR_FLOAT", equirect_width=0) == {"FINISHED"}
    columns, rows = np.meshgrid(np.arange(size), np.arange(size))
    texel = math.radians(90.0) / size
    for index, face in enumerate(envmap.FACES):
        colours = _read_face(tmp_path / f"cursor_cube_{face}.exr").reshape(-1, 3)
        decoded = colours * 2 - 1
        decoded /= np.linalg.norm(decoded, axis=1, keepdims=True)
        expected = envmap.cube_to_blender(envmap.cube_direction(index, ((columns + 0.5) / size).reshape(-1),
                                                                (1 - (rows + 0.5) / size).reshape(-1)))
        angles = np.arccos(np.clip(np.einsum("ij,ij->i", decoded, expected), -1, 1))
        assert angles.max() < 0.1 * texel, face
        mirrored = decoded.reshape(size, size, 3)[:, ::-1].reshape(-1, 3)
        assert np.arccos(np.clip(np.einsum("ij,ij->i", mirrored, expected), -1, 1)).max() > 5 * texel


def _scene_state(scene, obj=None):
    render = scene.render
    state = (scene.camera, render.resolution_x, render.resolution_y, render.resolution_percentage,
             render.image_settings.file_format, render.image_settings.color_depth, scene.cycles.samples,
             scene.frame_current, render.filepath, len(bpy.data.objects), len(bpy.data.cameras))
    return state + ((obj.visible_camera,) if obj is not None else ())


def _small_scene(scene):
    _world(scene, _sky_colour)
    _cycles(scene, 1)
    camera = bpy.data.objects.new("User Camera", bpy.data.cameras.new("User Camera"))
    scene.collection.objects.link(camera)
    scene.camera = camera
    scene.render.resolution_x, scene.render.resolution_y, scene.render.resolution_percentage = 640, 360, 50
    scene.render.image_settings.file_format = "JPEG"
    scene.frame_current = 7
    _emissive_sphere((3, 0, 0), (2.0, 0.5, 0.1))
    bpy.ops.mesh.primitive_ico_sphere_add(radius=0.5)
    ball = bpy.context.active_object
    ball.name = "Ball"
    select_only(ball)
    return ball


def test_the_scene_is_given_back_after_success_error_and_esc(scene, tmp_path, monkeypatch):
    ball = _small_scene(scene)
    before = _scene_state(scene, ball)
    assert bpy.ops.textury.build_cubemap(resolution=8, output_folder=str(tmp_path / "ok"),
                                         equirect_width=32) == {"FINISHED"}
    assert _scene_state(scene, ball) == before
    assert sorted(p.name for p in (tmp_path / "ok").iterdir()) == sorted(
        [f"Ball_cube_{face}.exr" for face in envmap.FACES] + ["Ball_equirect.exr"])
    # An error in the middle (the fourth face): the scene as it was, nothing written.
    renders = []
    original = cubemap._render

    def failing(scene_, path):
        renders.append(path)
        if len(renders) == 4:
            raise RuntimeError("the renderer fell over")
        return original(scene_, path)

    monkeypatch.setattr(cubemap, "_render", failing)
    with pytest.raises(RuntimeError, match="fell over"):
        list(cubemap.build_steps(bpy.context, cubemap.request_for(bpy.context, _options(), tmp_path / "error")))
    assert _scene_state(scene, ball) == before
    assert not (tmp_path / "error").exists() or not list((tmp_path / "error").iterdir())
    monkeypatch.setattr(cubemap, "_render", original)
    # Esc between faces closes the steps: the same.
    (tmp_path / "esc").mkdir()
    steps = cubemap.build_steps(bpy.context, cubemap.request_for(bpy.context, _options(), tmp_path / "esc"))
    assert next(steps) == pytest.approx(1 / 6)
    assert ball.visible_camera is False  # hidden from its own views while they render
    steps.close()
    assert _scene_state(scene, ball) == before
    assert not list((tmp_path / "esc").iterdir())


def _options(**overrides):
    values = {"center": "ACTIVE", "hide_active": True, "resolution": 8, "samples": 0, "layout": "FACES",
              "equirect_width": 16, "image_format": "EXR_HALF"}
    values.update(overrides)
    return type("Options", (), values)


def test_the_equirect_matches_cycles_panoramic_camera(scene, tmp_path):
    """Cube (128-pixel faces) -> equirect 512 x 256 against Cycles' own equirectangular panorama at the same
    point, in a procedural World with emissive objects: 4 samples, the default 1.5-pixel filter and no
    denoising for both, so that both are the same band-limited picture."""
    _world(scene, _sky_colour)
    _cycles(scene, 4)
    _emissive_sphere((3, 1, 0.5), (4.0, 1.0, 0.2))
    _emissive_sphere((-2, -3, 1.5), (0.2, 2.0, 4.0))
    scene.cursor.location = (0, 0, 0)
    assert bpy.ops.textury.build_cubemap(center="CURSOR", resolution=128, output_folder=str(tmp_path),
                                         image_format="EXR_FLOAT", equirect_width=512) == {"FINISHED"}
    ours = _read_face(tmp_path / "cursor_equirect.exr")
    camera = bpy.data.objects.new("Panorama", bpy.data.cameras.new("Panorama"))
    scene.collection.objects.link(camera)
    camera.data.type = "PANO"
    if hasattr(camera.data, "panorama_type"):
        camera.data.panorama_type = "EQUIRECTANGULAR"
    else:
        camera.data.cycles.panorama_type = "EQUIRECTANGULAR"
    camera.rotation_euler = (math.pi / 2, 0.0, -math.pi / 2)
    scene.camera = camera
    scene.render.resolution_x, scene.render.resolution_y = 512, 256
    scene.render.resolution_percentage = 100
    scene.render.image_settings.file_format = "OPEN_EXR"
    scene.render.image_settings.color_depth = "32"
    bpy.ops.render.render()
    bpy.data.images["Render Result"].save_render(str(tmp_path / "panorama.exr"))
    reference = _read_face(tmp_path / "panorama.exr")
    peak = reference.max()
    psnr = 10 * np.log10(peak ** 2 / np.mean((ours - reference) ** 2))
    assert psnr >= 40.0


def _mirror_ball_render(scene, material_of, size=48):
    """A camera looking at a unit sphere at the origin; ``returns (size, size, 3)`` of the render."""
    bpy.ops.mesh.primitive_uv_sphere_add(radius=1.0, segments=64, ring_count=32)
    ball = bpy.context.active_object
    bpy.ops.object.shade_smooth()
    ball.data.materials.append(material_of(ball))
    camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    scene.collection.objects.link(camera)
    camera.location = (0.0, -6.0, 1.0)
    camera.rotation_euler = (math.radians(80.5), 0.0, 0.0)
    camera.data.lens = 80
    scene.camera = camera
    scene.render.resolution_x = scene.render.resolution_y = size
    scene.render.resolution_percentage = 100
    scene.render.image_settings.file_format = "OPEN_EXR"
    bpy.ops.render.render()
    path = bpy.app.tempdir + "mirror.exr"
    bpy.data.images["Render Result"].save_render(path)
    pixels = _read_face(path)
    for obj in (ball, camera):
        bpy.data.objects.remove(obj)
    return pixels


def test_the_mirror_material_shows_what_a_cycles_mirror_sphere_reflects(scene, tmp_path):
    """In the same World (far away, so a map from the centre is exact), the material that looks the map up
    by the reflection vector renders like a perfect Glossy mirror."""
    _world(scene, _sky_colour)
    _cycles(scene, 16)
    bpy.ops.object.empty_add(location=(0, 0, 0))
    select_only(bpy.context.active_object)
    assert bpy.ops.textury.build_cubemap(center="CURSOR", resolution=64, output_folder=str(tmp_path),
                                         equirect_width=512, image_format="EXR_FLOAT") == {"FINISHED"}
    equirect = tmp_path / "cursor_equirect.exr"

    def ours(ball):
        return cubemap.set_material(ball, equirect)

    def glossy(ball):
        material = bpy.data.materials.new("Mirror")
        if material.node_tree is None:
            material.use_nodes = True
        tree = material.node_tree
        tree.nodes.clear()
        mirror = tree.nodes.new("ShaderNodeBsdfGlossy")
        mirror.inputs["Roughness"].default_value = 0.0
        mirror.inputs["Color"].default_value = (1.0, 1.0, 1.0, 1.0)
        output = tree.nodes.new("ShaderNodeOutputMaterial")
        tree.links.new(mirror.outputs["BSDF"], output.inputs["Surface"])
        return material

    mapped = _mirror_ball_render(scene, ours)
    reference = _mirror_ball_render(scene, glossy)
    on_ball = np.abs(reference - _mirror_ball_render(scene, lambda ball: bpy.data.materials.new("Plain"))).sum(2) > 0.05
    assert on_ball.mean() > 0.2
    assert np.abs(mapped - reference)[on_ball].mean() < 0.03 * reference[on_ball].mean()


def test_the_world_is_lit_by_the_map_and_the_panel_says_when_it_is_stale(scene, tmp_path):
    ball = _small_scene(scene)
    assert panels.environment_status(bpy.context) == "No cube map built yet"
    assert bpy.ops.textury.build_cubemap(resolution=8, output_folder=str(tmp_path), equirect_width=32,
                                         layout="CROSS_HORIZONTAL", set_world=True, set_material=True) == {"FINISHED"}
    assert (tmp_path / "Ball_cube_cross_horizontal.exr").is_file()
    background = next(n for n in scene.world.node_tree.nodes if n.type == "BACKGROUND")
    environment = background.inputs["Color"].links[0].from_node
    assert environment.type == "TEX_ENVIRONMENT"
    assert bpy.path.abspath(environment.image.filepath) == str(tmp_path / "Ball_equirect.exr")
    reflection = ball.active_material.node_tree.nodes[cubemap.WORLD_NODE].inputs["Vector"].links[0]
    assert reflection.from_socket.name == "Reflection"
    assert panels.environment_status(bpy.context).startswith("Up to date")
    ball.location.x += 1.0  # the centre moved
    bpy.context.view_layer.update()  # as the interface does before it draws the panel
    assert panels.environment_status(bpy.context).startswith("Stale")
    ball.location.x -= 1.0
    bpy.context.view_layer.update()
    assert panels.environment_status(bpy.context).startswith("Up to date")
    bpy.data.objects["Sphere"].location.z += 0.5  # the surroundings moved
    bpy.context.view_layer.update()
    assert panels.environment_status(bpy.context).startswith("Stale")
    assert bpy.ops.textury.build_cubemap(resolution=8, output_folder=str(tmp_path / "again"),
                                         equirect_width=32) == {"FINISHED"}
    assert panels.environment_status(bpy.context).startswith("Up to date")
    scene.world.node_tree.nodes["Background"].inputs["Strength"].default_value = 3.0  # the World changed
    assert panels.environment_status(bpy.context).startswith("Stale")


def test_the_engine_layout_is_the_cube_in_opengl_order_and_orientation(scene, tmp_path):
    _world(scene, _direction_colour)
    _cycles(scene, 1, filter_width=0.01)
    assert bpy.ops.textury.build_cubemap(center="CURSOR", resolution=8, output_folder=str(tmp_path / "ours"),
                                         image_format="EXR_FLOAT", equirect_width=0) == {"FINISHED"}
    assert bpy.ops.textury.build_cubemap(center="CURSOR", resolution=8, output_folder=str(tmp_path / "gl"),
                                         image_format="EXR_FLOAT", equirect_width=0, layout="ENGINE") == {"FINISHED"}
    ours = np.stack([_read_face(tmp_path / "ours" / f"cursor_cube_{face}.exr") for face in envmap.FACES])
    engine = np.stack([_read_face(tmp_path / "gl" / f"cursor_cube_gl_{face}.exr") for face in cubemap.ENGINE_FACES])
    np.testing.assert_allclose(engine, envmap.to_engine_faces(ours), atol=1e-6)
    strip = _read_face(tmp_path / "gl" / "cursor_cube_gl_strip.exr")
    np.testing.assert_allclose(strip, envmap.assemble(engine, "STRIP"), atol=1e-6)
    # The +X face as OpenGL reads it (sc = -rz, tc = -ry): its top left looks along cube +z (Blender -Y) and
    # up, where Textury's own +x face has Blender +Y: the engines' faces are mirrored.
    assert (engine[0, 0, 0] * 2 - 1)[1] < -0.3 and (engine[0, 0, 0] * 2 - 1)[2] > 0.3
    assert (ours[0, 0, 0] * 2 - 1)[1] > 0.3


@pytest.mark.parametrize(("options", "message"), [
    ({"resolution": 0}, "1 to 8192"), ({"resolution": 100000}, "1 to 8192"), ({"equirect_width": 1}, "2 to 16384"),
    ({"output_folder": "//cubes"}, "not saved"), ({"samples": -3}, "Samples"),
])
def test_bad_requests_are_refused_before_anything_renders(scene, tmp_path, options, message):
    ball = _small_scene(scene)
    before = _scene_state(scene, ball)
    arguments = {"resolution": 8, "output_folder": str(tmp_path / "out"), **options}
    with pytest.raises(RuntimeError, match=message):
        bpy.ops.textury.build_cubemap(**arguments)
    assert _scene_state(scene, ball) == before
    assert not (tmp_path / "out").exists()


def test_a_cube_map_at_the_active_object_needs_one(scene, tmp_path):
    bpy.context.view_layer.objects.active = None
    with pytest.raises(RuntimeError, match="active object"):
        bpy.ops.textury.build_cubemap(resolution=8, output_folder=str(tmp_path))


def test_a_cube_map_larger_than_the_memory_free_is_refused_before_it_renders(scene, tmp_path, monkeypatch):
    from addon.core.texture import bake  # noqa: PLC0415

    ball = _small_scene(scene)
    before = _scene_state(scene, ball)
    monkeypatch.setattr(bake, "available_memory", lambda: 256 << 20)
    with pytest.raises(RuntimeError, match="GiB of memory"):
        bpy.ops.textury.build_cubemap(resolution=2048, equirect_width=0, output_folder=str(tmp_path / "out"))
    assert _scene_state(scene, ball) == before and not (tmp_path / "out").exists()
    assert bpy.ops.textury.build_cubemap(resolution=8, equirect_width=16,
                                         output_folder=str(tmp_path / "small")) == {"FINISHED"}
