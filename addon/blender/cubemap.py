# SPDX-License-Identifier: GPL-3.0-or-later
"""Cube maps from six renders: the views, the scene's state kept and given back, the files, the World and
a reflective material, and the fingerprint that tells when a map is stale.

:func:`build_steps` is a generator: it renders one face per step (on the main thread: Blender renders
there only) and yields the fraction done, so the operator can show progress and stop on Esc between
faces; closing it, an error or Esc restore the scene exactly as it was. Files are written only when all
six faces are in.
"""

import hashlib
import math
import tempfile
from dataclasses import dataclass
from pathlib import Path

import bpy
import numpy as np
from mathutils import Matrix, Vector

from ..core.errors import TexturyError
from ..core.io import files, images
from ..core.texture import bake, envmap
from . import materials, mesh_io

# Output formats: suffix and bits, and whether the file holds linear light (the default for lighting).
FORMATS = {"EXR_HALF": (".exr", "half"), "EXR_FLOAT": (".exr", "float"), "HDR": (".hdr", "float"),
           "PNG8": (".png", 8), "PNG16": (".png", 16)}
WORLD_NODE = "Textury Environment"
MATERIAL_NAME = "Textury Reflection"
MAX_SIZE = 8192
# Textury's layouts and ENGINE: the six faces in OpenGL's order and orientation (envmap.to_engine_faces),
# as six files named as engines name the faces and as a 6 x 1 strip in that order.
LAYOUTS = (*envmap.LAYOUTS, "ENGINE")
ENGINE_FACES = ("posx", "negx", "posy", "negy", "posz", "negz")


@dataclass
class CubeRequest:
    """What to build: ``centre`` (world space), ``name`` of the outputs, ``folder``, face ``size``,
    ``samples`` (0: the scene's), ``layout`` (one of :data:`LAYOUTS`), ``equirect_width`` (0: none),
    ``image_format`` (a key of :data:`FORMATS`), the object to hide from camera rays (or None)."""

    centre: Vector
    name: str
    folder: Path
    size: int
    samples: int
    layout: str
    equirect_width: int
    image_format: str
    hidden: object = None

    def check(self) -> "CubeRequest":
        if not 1 <= int(self.size) <= MAX_SIZE:
            raise TexturyError(f"A cube face is 1 to {MAX_SIZE} pixels a side, not {self.size}")
        if int(self.samples) < 0:
            raise TexturyError(f"Samples are 0 (the scene's own) or more, not {self.samples}")
        if self.layout not in LAYOUTS:
            raise TexturyError(f"The layout is one of {', '.join(LAYOUTS)}, not {self.layout!r}")
        if not (self.equirect_width == 0 or 2 <= int(self.equirect_width) <= 16384):
            raise TexturyError(f"The equirectangular width is 0 (none) or 2 to 16384, not {self.equirect_width}")
        if self.image_format not in FORMATS:
            raise TexturyError(f"The format is one of {', '.join(FORMATS)}, not {self.image_format!r}")
        needed = self.memory_needed()
        free = bake.available_memory()
        if free is not None and needed > free * bake.MEMORY_SHARE:
            raise TexturyError(f"A cube of {self.size}-pixel faces needs about {needed / 2**30:.1f} GiB of memory and "
                               f"{free * bake.MEMORY_SHARE / 2**30:.1f} GiB can be had now; choose smaller faces")
        return self

    def memory_needed(self) -> int:
        """Bytes the faces hold at their peak: six RGB faces and their bordered copy in single precision,
        one face's render read back (four channels), and the equirectangular map."""
        face = int(self.size) ** 2 * 12
        equirect = int(self.equirect_width) * max(1, int(self.equirect_width) // 2) * 12
        return 12 * face + face * 4 // 3 + equirect

    def paths(self) -> dict:
        """Every file the build writes: ``{key: path}`` (faces by name, 'layout', 'equirect')."""
        suffix = FORMATS[self.image_format][0]
        stem = files.safe_name(self.name)
        made = {}
        if self.layout == "FACES":
            made.update({face: self.folder / f"{stem}_cube_{face}{suffix}" for face in envmap.FACES})
        elif self.layout == "ENGINE":
            made.update({face: self.folder / f"{stem}_cube_gl_{face}{suffix}" for face in ENGINE_FACES})
            made["layout"] = self.folder / f"{stem}_cube_gl_strip{suffix}"
        else:
            made["layout"] = self.folder / f"{stem}_cube_{self.layout.lower()}{suffix}"
        if self.equirect_width:
            made["equirect"] = self.folder / f"{stem}_equirect{suffix}"
        return made


def face_matrix(face: int, centre) -> Matrix:
    """The world matrix of a camera at ``centre`` looking along cube face ``face`` with the face's up:
    columns (right, up, -forward) in Blender's frame, right = forward x up."""
    forward = Vector(envmap.cube_to_blender(envmap.FORWARD[face]))
    up = Vector(envmap.cube_to_blender(envmap.UP[face]))
    right = forward.cross(up)
    matrix = Matrix((right, up, -forward)).transposed().to_4x4()
    matrix.translation = Vector(centre)
    return matrix


class _SceneState:
    """Everything a build changes in the scene, captured before and given back after (also on errors)."""

    def __init__(self, scene, hidden):
        render = scene.render
        self.values = {
            (render, "resolution_x"): render.resolution_x, (render, "resolution_y"): render.resolution_y,
            (render, "resolution_percentage"): render.resolution_percentage,
            (render, "pixel_aspect_x"): render.pixel_aspect_x, (render, "pixel_aspect_y"): render.pixel_aspect_y,
            (render, "use_border"): render.use_border, (render, "filepath"): render.filepath,
            (render.image_settings, "file_format"): render.image_settings.file_format,
            (render.image_settings, "color_depth"): render.image_settings.color_depth,
            (scene, "camera"): scene.camera, (scene, "frame_current"): scene.frame_current,
        }
        cycles = getattr(scene, "cycles", None)
        if cycles is not None:
            self.values[(cycles, "samples")] = cycles.samples
        eevee = getattr(scene, "eevee", None)
        if eevee is not None and hasattr(eevee, "taa_render_samples"):
            self.values[(eevee, "taa_render_samples")] = eevee.taa_render_samples
        if hidden is not None:
            self.values[(hidden, "visible_camera")] = hidden.visible_camera
        self.camera = None

    def restore(self):
        for (owner, name), value in self.values.items():
            if getattr(owner, name) != value:
                setattr(owner, name, value)
        if self.camera is not None:
            data = self.camera.data
            bpy.data.objects.remove(self.camera)
            bpy.data.cameras.remove(data)
            self.camera = None


def build_steps(context, request: CubeRequest):
    """Render the six faces, one per step: yields the fraction done after each; returns (as the
    generator's value) ``(faces (6, S, S, 3) float32, {key: written path})``. The scene is given back as
    it was whatever happens; nothing is written unless all six faces are rendered."""
    request.check()
    scene = context.scene
    targets = request.paths()
    files.check_targets(list(targets.values()))
    state = _SceneState(scene, request.hidden)
    faces = np.empty((6, request.size, request.size, 3), dtype=np.float32)
    try:
        camera = bpy.data.objects.new("Textury Cube Camera", bpy.data.cameras.new("Textury Cube Camera"))
        state.camera = camera
        scene.collection.objects.link(camera)
        camera.data.lens_unit = "FOV"
        camera.data.angle = math.pi / 2
        camera.data.sensor_fit = "AUTO"
        camera.data.shift_x = camera.data.shift_y = 0.0
        size = _scene_size(scene)
        camera.data.clip_start = 1e-3 * max(1e-3, size)
        camera.data.clip_end = 1e3 * max(1.0, size)
        scene.camera = camera
        render = scene.render
        render.resolution_x = render.resolution_y = request.size
        render.resolution_percentage = 100
        render.pixel_aspect_x = render.pixel_aspect_y = 1.0
        render.use_border = False
        if request.samples:
            if scene.render.engine == "CYCLES":
                scene.cycles.samples = request.samples
            elif hasattr(scene, "eevee") and hasattr(scene.eevee, "taa_render_samples"):
                scene.eevee.taa_render_samples = request.samples
        if request.hidden is not None:
            request.hidden.visible_camera = False
        with tempfile.TemporaryDirectory(prefix="textury-cube-") as scratch:
            for face in range(6):
                camera.matrix_world = face_matrix(face, request.centre)
                faces[face] = _render(scene, Path(scratch) / f"face{face}.exr")
                yield (face + 1) / 6
    finally:
        state.restore()
    return faces, write_outputs(faces, request, targets)


def _scene_size(scene) -> float:
    """The scene's extent (the largest distance between object origins, at least 1 unit)."""
    points = [obj.matrix_world.translation for obj in scene.objects if obj.type != "CAMERA"]
    if len(points) < 2:
        return 1.0
    low = Vector((min(p.x for p in points), min(p.y for p in points), min(p.z for p in points)))
    high = Vector((max(p.x for p in points), max(p.y for p in points), max(p.z for p in points)))
    return max((high - low).length, 1.0)


def _render(scene, path: Path) -> np.ndarray:
    """One render of the scene as linear light: ``returns (S, S, 3) float32``, rows top first."""
    settings = scene.render.image_settings
    settings.file_format = "OPEN_EXR"
    settings.color_depth = "32"
    bpy.ops.render.render()
    bpy.data.images["Render Result"].save_render(str(path))
    return images.read_image(path, kind="data")[::-1, :, :3].copy()


def write_outputs(faces, request: CubeRequest, targets: dict) -> dict:
    """The six faces (or their layout) and the equirectangular map, written atomically."""
    _, bits = FORMATS[request.image_format]

    def write(path, top_first):
        return images.write_image(path, np.ascontiguousarray(top_first[::-1]), kind="color", bits=bits)

    written = {}
    if request.layout == "FACES":
        for index, face in enumerate(envmap.FACES):
            written[face] = write(targets[face], faces[index])
    elif request.layout == "ENGINE":
        engine = envmap.to_engine_faces(faces)
        for index, face in enumerate(ENGINE_FACES):
            written[face] = write(targets[face], engine[index])
        written["layout"] = write(targets["layout"], envmap.assemble(engine, "STRIP"))
    else:
        written["layout"] = write(targets["layout"], envmap.assemble(faces, request.layout))
    if request.equirect_width:
        width = int(request.equirect_width)
        supersample = int(min(4, max(1, math.ceil(4 * request.size / width))))
        written["equirect"] = write(targets["equirect"], envmap.cube_to_equirect(faces, width, max(1, width // 2),
                                                                              supersample))
    return written


def set_world(scene, equirect_path: Path) -> None:
    """The World lit by the equirectangular map: an Environment Texture node (ours, reused) into the
    World's Background (made when it has none)."""
    world = scene.world or bpy.data.worlds.new("Textury World")
    scene.world = world
    if world.node_tree is None:
        world.use_nodes = True
    tree = world.node_tree
    background = next((n for n in tree.nodes if n.type == "BACKGROUND"), None)
    if background is None:
        background = tree.nodes.new("ShaderNodeBackground")
        output = next((n for n in tree.nodes if n.type == "OUTPUT_WORLD"), None) or tree.nodes.new(
            "ShaderNodeOutputWorld")
        tree.links.new(background.outputs["Background"], output.inputs["Surface"])
    node = tree.nodes.get(WORLD_NODE) or tree.nodes.new("ShaderNodeTexEnvironment")
    node.name = node.label = WORLD_NODE
    node.image = _load_linear(equirect_path)
    node.location = (background.location.x - 320, background.location.y)
    tree.links.new(node.outputs["Color"], background.inputs["Color"])


def set_material(obj, equirect_path: Path):
    """``obj`` shows the map as a perfect mirror: Texture Coordinate (Reflection) -> Environment Texture ->
    Emission, the course material's environment mapping inside Blender. The material (ours, reused)
    takes the object's active slot. ``returns`` it."""
    material = materials.node_material(MATERIAL_NAME)
    tree = material.node_tree
    coordinates = tree.nodes.new("ShaderNodeTexCoord")
    texture = tree.nodes.new("ShaderNodeTexEnvironment")
    texture.name = texture.label = WORLD_NODE
    texture.image = _load_linear(equirect_path)
    emission = tree.nodes.new("ShaderNodeEmission")
    output = tree.nodes.new("ShaderNodeOutputMaterial")
    coordinates.location, texture.location, emission.location = (-700, 0), (-450, 0), (-150, 0)
    tree.links.new(coordinates.outputs["Reflection"], texture.inputs["Vector"])
    tree.links.new(texture.outputs["Color"], emission.inputs["Color"])
    tree.links.new(emission.outputs["Emission"], output.inputs["Surface"])
    if obj.material_slots:
        obj.material_slots[obj.active_material_index].material = material
    else:
        obj.data.materials.append(material)
    return material


def _load_linear(path: Path):
    """The map as a Blender image (EXR and HDR load as linear light, PNG as sRGB: Blender's defaults)."""
    image = bpy.data.images.load(str(path), check_existing=True)
    image.reload()
    return image


def fingerprint(scene, centre, exclude=None) -> str:
    """What a cube map shows, in one hash: the centre, every other object's transform, visibility and
    materials (their node values), and the World's nodes (Textury's own environment node left out, so
    lighting the World with the map does not make it stale)."""
    digest = hashlib.sha256()

    def add(*values):
        for value in values:
            digest.update(repr(value).encode())

    add(tuple(round(c, 6) for c in centre))
    for obj in sorted(scene.objects, key=lambda o: o.name):
        if obj == exclude or obj.type == "CAMERA":
            continue
        add(obj.name, obj.type, [tuple(round(v, 6) for v in row) for row in obj.matrix_world],
            obj.hide_render, obj.visible_camera)
        for slot in obj.material_slots:
            material = slot.material
            _add_tree(add, material.node_tree if material else None, material.name if material else "")
        if obj.type == "LIGHT":
            add(obj.data.type, obj.data.energy, tuple(obj.data.color))
    world = scene.world
    _add_tree(add, world.node_tree if world else None, world.name if world else "", skip=WORLD_NODE)
    if world is not None:
        add(tuple(world.color))
    return digest.hexdigest()[:16]


def _add_tree(add, tree, name, skip=None):
    add(name)
    if tree is None:
        return
    for node in sorted(tree.nodes, key=lambda n: n.name):
        if node.name == skip:
            continue
        add(node.bl_idname, node.name)
        for socket in node.inputs:
            value = getattr(socket, "default_value", None)
            try:
                value = tuple(value)
            except TypeError:
                pass
            add(socket.identifier, value, socket.is_linked)
        image = getattr(node, "image", None)
        if image is not None:
            add(image.filepath)
    for link in tree.links:
        add(link.from_node.name, link.from_socket.identifier, link.to_node.name, link.to_socket.identifier)


def request_for(context, props, folder: Path) -> CubeRequest:
    """The build asked for by ``props`` (the operator's options) in ``context``."""
    obj = context.active_object
    if props.center == "ACTIVE":
        if obj is None:
            raise TexturyError("Choose an active object to build the cube map around, or build it at the 3D cursor")
        centre = mesh_io.world_centre(obj)
        name, hidden = obj.name, obj if props.hide_active else None
    else:
        centre, name, hidden = context.scene.cursor.location.copy(), "cursor", None
    return CubeRequest(centre, name, folder, props.resolution, props.samples, props.layout, props.equirect_width,
                       props.image_format, hidden).check()
