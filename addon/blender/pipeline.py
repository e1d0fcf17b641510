# SPDX-License-Identifier: GPL-3.0-or-later
"""The headless batch pipeline: import meshes, map them, preview and export, with the operators' own
functions (nothing here is a second implementation of what the operators do)."""

import math
import traceback
from dataclasses import dataclass, field
from pathlib import Path

import bpy
import numpy as np
from mathutils import Vector

from ..core import bump, distortion, files, hypertexture, images, mapping, sheet
from ..core.errors import TexturyError
from . import baking, cubemap, materials, mesh_io, uvmap, volumes

IMPORTERS = {".obj": "obj", ".glb": "gltf", ".gltf": "gltf", ".fbx": "fbx", ".ply": "ply", ".stl": "stl",
             ".blend": "blend"}
# The preview camera stands this many times the objects' radius away (a 50 mm lens frames them).
PREVIEW_DISTANCE = 3.2


@dataclass
class JobResult:
    """One input file's outcome, for the batch log."""

    source: Path
    ok: bool
    message: str
    outputs: list = field(default_factory=list)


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


def export_obj(objects, path: Path, uv_layer: str) -> Path:
    """Write ``objects`` to an OBJ whose texture coordinates are the UV map ``uv_layer``, atomically."""
    for obj in objects:
        layer = obj.data.uv_layers.get(uv_layer)
        if layer is not None:
            obj.data.uv_layers.active = layer
    for obj in bpy.context.view_layer.objects:
        obj.select_set(obj in objects)
    return _atomic(path, lambda temporary: bpy.ops.wm.obj_export(
        filepath=temporary, export_selected_objects=True, export_materials=False, export_uv=True))


def render_preview(objects, path: Path, size: int = 512, samples: int = 32) -> Path:
    """A Cycles (CPU) preview of ``objects`` seen from the front right, lit by a sun from the upper left
    and a soft grey world (so the shape reads), denoised, written to ``path`` as PNG (atomically). The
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


def map_file(source: Path, out_dir: Path, options: mapping.MappingOptions, uv_layer: str = "Textury",
             grid_image: Path | None = None, preview_size: int = 512, texture: str | None = None,
             texture_params=None, resolution: int = 512, scale_mode: str = "FIT", name: str | None = None,
             layout_size: int = 0, channels=("COLOR", "SPECULAR"), bump_settings=None,
             cubemap_size: int = 0, hypertexture: str | None = None, voxel_size: float | None = None) -> JobResult:
    """The batch job for one file: import, map into ``uv_layer``, export the OBJ, optionally bake the
    procedural ``texture`` through the new UVs (PNG maps of ``channels`` wired into the material, a normal
    map made as ``bump_settings`` say, see :func:`bump_for`; the texture's features per object unit or
    across the object's box, ``scale_mode``), and render a preview (of
    the bake, else of ``grid_image``). The files are named after ``name`` (default: the file's name); with
    ``layout_size`` the UV layout is drawn too (``<name>_layout.png``, that many texels a side); with
    ``cubemap_size`` a cube map of what surrounds the largest object (:func:`build_cubemap`); with
    ``hypertexture`` that hypertexture round each object (:func:`bake_hypertexture`).

    Works in the current scene and clears it afterwards. The files are made in a private folder inside
    ``out_dir`` and moved into place only when all of them are done, so a file that fails leaves nothing
    behind. Errors are returned, not raised, so one bad file does not stop a folder; an error that is not
    Textury's own becomes a message too (its details go to the console).
    """
    source = Path(source)
    out_dir = Path(out_dir)
    stem = files.safe_name(name or source.stem)
    try:
        with files.staging(out_dir, stem) as stage:
            objects = import_mesh_file(source)
            # AUTO judges overlaps at the finer of its usual resolution and the bake's.
            reports = uvmap.map_objects(objects, options, uv_layer,
                                        resolution=max(distortion.OVERLAP_RESOLUTION, resolution if texture else 0))
            outputs = [export_obj(objects, stage / f"{stem}.obj", uv_layer)]
            if layout_size:
                outputs.append(write_layout(objects, uv_layer, stage / f"{stem}_layout.png", layout_size))
            if texture is not None:
                for obj in objects:
                    settings = bump_for(obj, bump_settings, scale_mode) if "NORMAL" in channels else None
                    bake_input = baking.read_bake_input(obj, uv_layer, settings.space if settings else None)
                    baked = baking.bake_frames(
                        bake_input, texture, texture_params, (resolution, resolution), 1, 16, [(None, 0.0)], stage,
                        "PNG8", channels, name=output_stem(stem, obj, objects), scale_mode=scale_mode,
                        bump_settings=settings)
                    made = baked[0][1]
                    baking.wire_material(obj, made, uv_layer, every_material=True, bump_settings=settings)
                    outputs += list(made.values())
            elif grid_image is not None:
                image = materials.load_image(str(grid_image))
                for obj in objects:
                    materials.show_image(obj, image, uv_layer, "REPEAT", every_material=True)
            if cubemap_size:
                outputs += build_cubemap(objects, stage, stem, cubemap_size)
            if hypertexture:
                for obj in objects:
                    outputs += bake_hypertexture(obj, hypertexture, stage, output_stem(stem, obj, objects), voxel_size)
            if preview_size and (texture is not None or grid_image is not None):
                outputs.append(render_preview(objects, stage / f"{stem}.png", preview_size))
            outputs = files.publish(stage, outputs, out_dir)
        summary = "; ".join(f"{name}: {report.summary()}" for name, _, report in reports)
        baked = f", {texture.lower()} baked" if texture else ""
        kind = "auto" if options.auto else {"ATLAS": f"atlas ({options.unwrap_preset.lower()})"}.get(
            options.mapping, options.mapping.lower())
        return JobResult(source, True, f"{kind} mapping{baked}, {summary}", outputs)
    except TexturyError as error:
        return JobResult(source, False, str(error))
    except (KeyboardInterrupt, SystemExit):
        raise
    except Exception as error:  # a defect, or a Blender error we did not foresee: this file fails alone
        traceback.print_exc()
        return JobResult(source, False, f"Textury hit an internal error ({type(error).__name__}: {error}); "
                                        "the details are above on the console")
    finally:
        if source.suffix.lower() == ".blend":  # a file was opened: back to an empty one, its settings gone
            bpy.ops.wm.read_factory_settings(use_empty=True)
        else:
            clear_scene()


# Without a voxel size, a hypertexture's grid has this many voxels along the object's longest side.
HYPERTEXTURE_VOXELS = 128


def bake_hypertexture(obj, name: str, folder: Path, stem: str, voxel_size=None) -> list:
    """The hypertexture ``name`` (its default parameters, in object units) round ``obj`` as
    ``<stem>_<name>.vdb``, shown by a Volume object beside it (so the preview renders it): ``returns`` the
    paths. ``voxel_size`` defaults to the object's longest side over :data:`HYPERTEXTURE_VOXELS`."""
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
