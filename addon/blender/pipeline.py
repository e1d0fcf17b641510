# SPDX-License-Identifier: GPL-3.0-or-later
"""The headless batch pipeline: import meshes, map them, preview and export, with the operators' own
functions (nothing here is a second implementation of what the operators do)."""

import math
import time
from contextlib import contextmanager
from pathlib import Path

import bpy
import numpy as np
from mathutils import Vector

from ..core.errors import TexturyError
from ..core.io import files, images
from ..core.texture import bump, sheet
from ..core.uv import distortion
from . import baking, materials, mesh_io, uvmap

# Material baking, cube maps and hypertextures (node_bake, cubemap, volumes, core.hypertexture) are
# imported where they are used: a batch asset that asks for none of them starts sooner without them.

IMPORTERS = {".obj": "obj", ".glb": "gltf", ".gltf": "gltf", ".fbx": "fbx", ".ply": "ply", ".stl": "stl",
             ".blend": "blend"}
# The preview camera stands this many times the objects' radius away (a 50 mm lens frames them).
PREVIEW_DISTANCE = 3.2


def import_mesh_file(path: Path) -> list:
    """Import an OBJ, glTF / GLB, FBX, PLY or STL file into the current scene, or open a .blend file (its
    scene's meshes; nothing of it runs); ``returns`` the new mesh objects (Blender's own readers read the
    data).

    The importers turn Y-up files into Blender's Z-up frame with an object rotation; it is baked into the
    mesh so that local coordinates, which mappings read, are Z-up.
    """
    path = Path(path)
    kind = IMPORTERS.get(path.suffix.lower())
    if kind is None:
        raise TexturyError(f"'{path.name}': Textury imports {', '.join(sorted(IMPORTERS))} files")
    if not path.is_file():
        raise TexturyError(f"'{path}' does not exist")
    before = set(bpy.data.objects)
    try:
        if kind == "obj":
            bpy.ops.wm.obj_import(filepath=str(path))
        elif kind == "gltf":
            bpy.ops.import_scene.gltf(filepath=str(path))
        elif kind == "fbx":
            bpy.ops.import_scene.fbx(filepath=str(path))
        elif kind == "blend":
            # Opened, not appended, with nothing of it allowed to run: no registered text block, no Python
            # driver expression, no start-up script (assets come from anywhere).
            bpy.ops.wm.open_mainfile(filepath=str(path), load_ui=False, use_scripts=False)
            before = set()
        elif kind == "ply":
            bpy.ops.wm.ply_import(filepath=str(path))
        else:
            bpy.ops.wm.stl_import(filepath=str(path))
    except RuntimeError as error:
        raise TexturyError(f"'{path.name}' could not be imported: {str(error).strip()}") from None
    objects = [obj for obj in set(bpy.context.scene.objects) - before if obj.type == "MESH"]
    if not objects:
        raise TexturyError(f"'{path.name}' holds no mesh")
    for obj in bpy.context.view_layer.objects:
        obj.select_set(obj in objects)
    bpy.context.view_layer.objects.active = objects[0]
    # glTF files share one mesh between several objects (instances) and hang objects under parents that
    # carry the Y-up turn: every object gets a mesh of its own and its whole transform but the location.
    for obj in objects:
        if obj.data.users > 1:
            obj.data = obj.data.copy()
    if any(obj.parent is not None for obj in objects):
        bpy.ops.object.parent_clear(type="CLEAR_KEEP_TRANSFORM")
    bpy.ops.object.transform_apply(location=False, rotation=True, scale=True)
    return sorted(objects, key=lambda obj: obj.name)


def render_preview(objects, path: Path, size: int = 512, samples: int = 8) -> Path:
    """A Cycles (CPU) preview of ``objects`` seen from the front right, lit by a sun from the upper left
    and a soft grey world (so the shape reads), denoised (8 samples and OpenImageDenoise's fast quality: a
    thumbnail looks as at 32 samples and its high quality, at a fifth of the time), written to ``path`` as PNG
    (atomically). The
    camera stands off by the objects' size and clips just before and behind them, so millimetre parts and
    kilometre scans alike fill the frame."""
    scene = bpy.context.scene
    low, high = mesh_io.world_bounds(objects)
    centre = (low + high) / 2
    radius = max((high - low).length / 2, 1e-9)
    camera = bpy.data.objects.new("Textury Preview", bpy.data.cameras.new("Textury Preview"))
    scene.collection.objects.link(camera)
    direction = Vector((math.cos(math.radians(-60)), math.sin(math.radians(-60)), 0.45)).normalized()
    distance = radius * PREVIEW_DISTANCE
    camera.location = centre + direction * distance
    camera.rotation_euler = (-direction).to_track_quat("-Z", "Y").to_euler()
    camera.data.lens = 50
    camera.data.clip_start = max(distance - 1.5 * radius, distance * 1e-3)
    camera.data.clip_end = distance + 1.5 * radius
    sun = bpy.data.objects.new("Textury Preview Sun", bpy.data.lights.new("Textury Preview Sun", "SUN"))
    sun.data.energy = 2.5
    sun.rotation_euler = (math.radians(40), math.radians(-25), math.radians(-20))
    scene.collection.objects.link(sun)
    grey_sky(scene)
    previous_camera = scene.camera
    scene.camera = camera
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = samples
    scene.cycles.use_denoising = True  # OpenImageDenoise on the CPU: clean at a few samples
    scene.cycles.denoising_quality = "FAST"
    scene.cycles.denoising_prefilter = "FAST"
    scene.render.resolution_x = scene.render.resolution_y = size
    scene.render.resolution_percentage = 100
    scene.render.image_settings.file_format = "PNG"
    scene.view_settings.view_transform = "Standard"
    try:
        return _atomic(path, lambda temporary: _render_to(scene, temporary))
    finally:
        scene.camera = previous_camera
        bpy.data.objects.remove(camera)
        light = sun.data
        bpy.data.objects.remove(sun)
        bpy.data.lights.remove(light)


def grey_sky(scene, world=None) -> None:
    """A soft grey sky (linear 0.5) as the scene's World: ``world``, the scene's own, or a new one."""
    world = world or scene.world or bpy.data.worlds.new("Textury Sky")
    scene.world = world
    world.color = (0.5, 0.5, 0.5)
    if world.node_tree is not None:
        background = next((n for n in world.node_tree.nodes if n.type == "BACKGROUND"), None)
        if background is not None:
            background.inputs["Color"].default_value = (0.5, 0.5, 0.5, 1.0)


def _render_to(scene, temporary: str) -> None:
    scene.render.filepath = temporary
    bpy.ops.render.render(write_still=True)


def _atomic(path: Path, write) -> Path:
    """Call ``write(temporary_path)`` and rename the result into ``path``; nothing half-written remains."""
    with files.atomic_write(path) as temporary:
        write(temporary)
    return Path(path)


def output_stem(stem: str, obj, objects) -> str:
    """How the files made for ``obj`` are named: ``stem`` (the file's name), and the object's too when the
    file holds several objects (never a path: object names from files are cleaned)."""
    return stem if len(objects) == 1 else f"{stem}_{files.safe_name(obj.name)}"


def write_layout(objects, uv_layer: str, path: Path, size: int) -> Path:
    """The UV map ``uv_layer`` of ``objects`` drawn into one picture (:func:`sheet.layout_image`), as PNG."""
    background = np.asarray(sheet.BACKGROUND, dtype=np.float32)
    picture = np.empty((size, size, 3), dtype=np.float32)
    picture[:] = background
    for obj in objects:
        arrays = mesh_io.read_mesh(obj.data)
        drawn = sheet.layout_image(mesh_io.read_uv(obj.data, uv_layer), arrays.face_start, size)
        shown = (drawn != background).any(axis=2)
        picture[shown] = drawn[shown]
    return images.write_image(path, picture, kind="color")


# How each input format is written back with its new UV map (STL holds no texture coordinates, and a
# .blend comes out as the .blend output: both give an OBJ for the mesh output).
MESH_FORMATS = {".obj": ".obj", ".fbx": ".fbx", ".ply": ".ply", ".glb": ".glb", ".gltf": ".glb"}


class Stages:
    """The timings of an asset's stages, and ``say(stage)`` told as each begins (progress for people)."""

    def __init__(self, say=None):
        self.say = say or (lambda stage: None)
        self.seconds = {}

    @contextmanager
    def stage(self, name: str):
        self.say(name)
        began = time.monotonic()
        try:
            yield
        finally:
            self.seconds[name] = round(self.seconds.get(name, 0.0) + time.monotonic() - began, 4)


def process_asset(source: Path, folder: Path, stem: str, settings, say=None, threads: int | None = None,
                  memory_limit: int | None = None) -> dict:
    """The batch's work on one input file, with the operators' functions: import, map into the UV map,
    bake the textures (the first one wired into the materials), the cube map and hypertexture asked for,
    then the outputs of ``settings.outputs`` (a :class:`addon.batch.settings.AssetSettings`), all named
    ``<stem>...`` in ``folder``. ``say(stage)`` is told as each stage begins; ``threads`` caps the cores
    the bakes and renders use, ``memory_limit`` the bytes a bake may take (a bake that needs more is
    refused, with the usual message).

    Everything is made in a private folder inside ``folder`` and moved into place only when all is done,
    so an asset that fails leaves none of its files. ``returns`` what its record says: 'outputs' (paths),
    'message', 'objects' (per object: the mapping's report and its distortion), 'timings' (seconds per
    stage). Raises :class:`TexturyError` for what the user can mend; other errors propagate.
    """
    source, folder = Path(source), Path(folder)
    stages = Stages(say)
    options = settings.mapping_options()
    uv_layer = settings.uv_layer
    wanted = set(settings.outputs)
    with files.staging(folder, stem) as stage:
        with stages.stage("import"):
            objects = import_mesh_file(source)
            _limit_threads(bpy.context.scene, threads)
        with stages.stage("map"):
            resolution = settings.resolution if settings.textures else 0
            reports = uvmap.map_objects(objects, options, uv_layer,
                                        resolution=max(distortion.OVERLAP_RESOLUTION, resolution))
            measured = measure_objects(objects, uv_layer, reports, settings.resolution, _mapping_name(options))
        outputs = []
        for index, texture in enumerate(settings.textures):
            with stages.stage(f"bake {texture.name.lower()}"):
                outputs += bake_texture(objects, texture, settings, stage, stem, wire=index == 0
                                        and not settings.bake_material, threads=threads, memory_limit=memory_limit)
        if settings.bake_material:
            with stages.stage("bake material"):
                outputs += bake_materials(objects, settings, stage, stem, threads)
        if not settings.textures and settings.grid:
            image = materials.load_image(str(settings.grid))
            for obj in objects:
                materials.show_image(obj, image, uv_layer, "REPEAT", every_material=True)
        with stages.stage("export"):
            suffix = MESH_FORMATS.get(source.suffix.lower(), ".obj")
            if "MESH" in wanted:
                outputs.append(export_mesh(objects, stage / f"{stem}{suffix}", uv_layer))
            if "GLB" in wanted and not ("MESH" in wanted and suffix == ".glb"):
                outputs.append(export_mesh(objects, stage / f"{stem}.glb", uv_layer))
            if "LAYOUT" in wanted:
                outputs.append(write_layout(objects, uv_layer, stage / f"{stem}_layout.png",
                                            max(settings.preview, 256)))
        if settings.cubemap:
            with stages.stage("cube map"):
                outputs += build_cubemap(objects, stage, stem, settings.cubemap)
        if settings.hypertexture:
            with stages.stage("hypertexture"):
                for obj in objects:
                    outputs += bake_hypertexture(obj, settings.hypertexture, stage, output_stem(stem, obj, objects),
                                                 settings.voxel_size)
        if "PREVIEW" in wanted and settings.preview:
            with stages.stage("preview"):
                outputs.append(render_preview(objects, stage / f"{stem}.png", settings.preview))
        if "BLEND" in wanted:
            with stages.stage("save"):
                outputs.append(save_blend(stage / f"{stem}.blend", stage))
        outputs = files.publish(stage, outputs, folder)
    summary = "; ".join(f"{entry['object']}: {entry['report']}" for entry in measured)
    baked = "".join(f", {texture.name.lower()} baked" for texture in settings.textures)
    kind = "auto" if options.auto else _mapping_name(options)
    return {"outputs": outputs, "message": f"{kind} mapping{baked}, {summary}", "objects": measured,
            "timings": stages.seconds}


def _mapping_name(options) -> str:
    """The mapping's name for people: 'cube', 'atlas (fast)'."""
    if options.mapping == "ATLAS":
        return f"atlas ({options.unwrap_preset.lower()})"
    return options.mapping.lower()


def _limit_threads(scene, threads) -> None:
    """Cycles renders on ``threads`` cores (None: all of them)."""
    if threads:
        scene.render.threads_mode = "FIXED"
        scene.render.threads = int(threads)


def measure_objects(objects, uv_layer: str, reports, resolution: int, kind: str) -> list:
    """Per object: the mapping's report line, the mapping (``kind``, or what AUTO chose), its distortion
    (L2 and largest stretch, flipped and overlapping faces, the share of the square used) and its texel
    density (texels per world unit at ``resolution``); object coordinates are world units here (the import
    applies rotation and scale)."""
    said = {name: report for name, _, report in reports}
    measured = []
    for obj in objects:
        arrays = mesh_io.read_mesh(obj.data, edges=True)
        uv = mesh_io.read_uv(obj.data, uv_layer)
        found = distortion.measure(arrays.positions, arrays.corner_vert, arrays.face_start, uv,
                                   mesh_edges=arrays.mesh_edges(), triangles=arrays.triangles())
        summary = found.summary()
        surface, covered = float(found.surface_area.sum()), float(np.abs(found.uv_area).sum())
        measured.append({
            "object": obj.name, "report": said[obj.name].summary() if obj.name in said else "",
            "mapping": next((note[len("AUTO chose "):].split(":")[0] for note in
                             (said[obj.name].notes if obj.name in said else []) if note.startswith("AUTO chose ")),
                            kind),
            "faces": summary.faces, "stretch_l2": _finite(summary.l2), "stretch_max": _finite(summary.linf),
            "flipped": summary.flipped, "overlapping": summary.overlapping, "usage": _finite(summary.usage),
            "texel_density": _finite(resolution * math.sqrt(covered / surface)) if surface > 0 else None})
    return measured


def _finite(value):
    return round(float(value), 4) if math.isfinite(value) else None


def bake_texture(objects, texture, settings, folder: Path, stem: str, wire: bool, threads=None,
                 memory_limit=None) -> list:
    """One solid texture (a :class:`addon.batch.settings.Texture`) baked through the new UV map of each
    of ``objects`` into ``folder`` (its channels, every frame), the still or first frame's maps wired into
    the objects' materials when ``wire``: ``returns`` the paths."""
    written = []
    for obj in objects:
        bump_settings = bump_for(obj, settings.bump_settings(), settings.scale_mode) \
            if "NORMAL" in texture.channels else None
        bake_input = baking.read_bake_input(obj, settings.uv_layer, bump_settings.space if bump_settings else None)
        baked = baking.bake_frames(
            bake_input, texture.name, texture.params, (settings.resolution, settings.resolution),
            settings.supersampling, settings.margin, settings.frame_times(), folder, settings.format,
            texture.channels, name=output_stem(stem, obj, objects), scale_mode=settings.scale_mode,
            bump_settings=bump_settings, threads=threads, memory_limit=memory_limit)
        if wire:
            baking.wire_material(obj, baked[0][1], settings.uv_layer, every_material=True,
                                 bump_settings=bump_settings)
        written += [path for _, made in baked for path in made.values()]
    return written


def bake_materials(objects, settings, folder: Path, stem: str, threads=None) -> list:
    """Each object's active material, its own node tree, baked into one map per Principled BSDF input it
    feeds (:mod:`node_bake`) and a copy of it wired to them: ``returns`` the paths. An object without a
    material is left as it is; a material with a node Textury cannot evaluate fails the asset, naming it."""
    from . import node_bake  # noqa: PLC0415

    written = []
    for obj in objects:
        if obj.active_material is None:
            continue
        plan = node_bake.read_material(obj.active_material)
        if not plan.targets and not plan.unsupported:
            continue  # nothing in it comes from nodes: its constants need no map
        maps = node_bake.bake_material(obj, plan, settings.uv_layer, (settings.resolution, settings.resolution),
                                       settings.supersampling, settings.margin, folder, settings.format,
                                       threads=threads, named_after=output_stem(stem, obj, objects))
        node_bake.wired_copy(obj, plan, maps, settings.uv_layer)
        written += list(maps.values())
    return written


def export_mesh(objects, path: Path, uv_layer: str) -> Path:
    """``objects`` with ``uv_layer`` as their active UV map, written atomically in the format of
    ``path``'s suffix: OBJ (texture coordinates = that map), FBX, PLY (its one UV set) or GLB (the
    materials with their images embedded)."""
    path = Path(path)
    for obj in objects:
        layer = obj.data.uv_layers.get(uv_layer)
        if layer is not None:
            obj.data.uv_layers.active = layer
    for obj in bpy.context.view_layer.objects:
        obj.select_set(obj in objects)
    suffix = path.suffix.lower()
    if suffix == ".obj":
        return _atomic(path, lambda temporary: bpy.ops.wm.obj_export(
            filepath=temporary, export_selected_objects=True, export_materials=False, export_uv=True))
    if suffix == ".fbx":
        return _atomic(path, lambda temporary: bpy.ops.export_scene.fbx(
            filepath=temporary, use_selection=True, path_mode="STRIP"))
    if suffix == ".ply":
        return _atomic(path, lambda temporary: bpy.ops.wm.ply_export(
            filepath=temporary, export_selected_objects=True, export_uv=True))
    if suffix == ".glb":
        return _atomic(path, lambda temporary: bpy.ops.export_scene.gltf(
            filepath=temporary, export_format="GLB", use_selection=True, export_materials="EXPORT",
            export_animations=False))
    raise TexturyError(f"Textury does not write '{suffix}' meshes")


def save_blend(path: Path, folder: Path) -> Path:
    """The open file saved as a copy at ``path`` (atomically), every image it uses that lies in ``folder``
    referred to by a path relative to the .blend (so the folder can move): ``returns`` the path. Call it
    last: the images' paths change."""
    folder = Path(folder).resolve()
    for image in bpy.data.images:
        if image.source != "FILE" or not image.filepath:
            continue
        try:
            inside = Path(bpy.path.abspath(image.filepath)).resolve().relative_to(folder)
        except ValueError:
            continue
        image.filepath_raw = "//" + inside.as_posix()
    return _atomic(path, lambda temporary: bpy.ops.wm.save_as_mainfile(
        filepath=temporary, copy=True, check_existing=False, compress=True, relative_remap=False))


# Without a voxel size, a hypertexture's grid has this many voxels along the object's longest side.
HYPERTEXTURE_VOXELS = 128


def bake_hypertexture(obj, name: str, folder: Path, stem: str, voxel_size=None) -> list:
    """The hypertexture ``name`` (its default parameters, in object units) round ``obj`` as
    ``<stem>_<name>.vdb``, shown by a Volume object beside it (so the preview renders it): ``returns`` the
    paths. ``voxel_size`` defaults to the object's longest side over :data:`HYPERTEXTURE_VOXELS`."""
    from ..core.texture import hypertexture  # noqa: PLC0415
    from . import volumes  # noqa: PLC0415

    spec = hypertexture.hypertexture_spec(name)
    values = spec.resolve()
    shell = float(values[spec.shell])
    prepared = volumes.read_triangles(obj)
    if voxel_size is None:
        extent = float((prepared[0].max(axis=0) - prepared[0].min(axis=0)).max())
        voxel_size = (extent + 2 * shell) / HYPERTEXTURE_VOXELS
    written = volumes.bake(obj, name, None, voxel_size, [(None, 0.0)], folder, prepared=prepared,
                           stem=f"{stem}_{name.lower()}")
    volumes.add_volume(obj, name, written, values)
    return [path for _, path in written]


def build_cubemap(objects, folder: Path, stem: str, size: int, samples: int = 16, around=None) -> list:
    """A cube map of what surrounds ``around`` (default: the largest of ``objects``), from its bounding
    box's centre, itself hidden from the camera: the six faces and an equirectangular map ``4 size`` wide,
    linear EXR, named ``<stem>_cube_<face>.exr`` and ``<stem>_equirect.exr`` (the last one in the list);
    rendered by Cycles on the CPU at ``samples``, not denoised, under a soft grey sky when the file brings
    no World.
    ``returns`` the paths."""
    from . import cubemap  # noqa: PLC0415

    scene = bpy.context.scene
    largest = around or max(objects, key=lambda obj: len(obj.data.polygons))
    if scene.world is None:
        grey_sky(scene)
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.use_denoising = False  # a denoiser's guesses would light the scene that uses the map
    request = cubemap.CubeRequest(mesh_io.world_centre(largest), stem, folder, size, samples, "FACES",
                                  4 * size, "EXR_HALF", largest).check()
    steps = cubemap.build_steps(bpy.context, request)
    while True:
        try:
            next(steps)
        except StopIteration as done:
            return list(done.value[1].values())


# With the texture fitted to the object (scale mode FIT) and no distance given, bumps stand out by this
# share of the object's longest side, so the same job looks alike on a millimetre part and a museum scan.
FIT_BUMP_SHARE = 0.02


def bump_for(obj, settings, scale_mode: str):
    """``settings`` (a :class:`bump.BumpSettings`, or None for the defaults) with its distance filled in
    when it is None: :data:`FIT_BUMP_SHARE` of the object's longest world-space side in FIT mode, the
    operator's 0.1 world units in OBJECT mode. ``returns`` checked settings."""
    settings = settings or bump.BumpSettings(None)
    if settings.distance is None:
        distance = 0.1
        if scale_mode == "FIT":
            low, high = mesh_io.world_bounds([obj])
            size = max(high - low)
            distance = FIT_BUMP_SHARE * size if size > 0 else 0.1
        settings = bump.BumpSettings(distance, settings.space, settings.green)
    return settings.check()


def clear_scene() -> None:
    """Remove every object and orphaned mesh, material and image from the current file."""
    bpy.data.batch_remove(list(bpy.data.objects))
    for collection in (bpy.data.meshes, bpy.data.materials, bpy.data.cameras, bpy.data.images):
        orphans = [item for item in collection if item.users == 0]
        if orphans:
            bpy.data.batch_remove(orphans)
