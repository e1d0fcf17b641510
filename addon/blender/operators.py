# SPDX-License-Identifier: GPL-3.0-or-later
"""Operators: each gathers its properties, calls one glue function, reports, and finishes or cancels."""

from pathlib import Path

import bpy

from ..core.errors import TexturyError
from ..core.texture import bake, hypertexture, procedural
from ..core.uv import distortion
from . import analysis, baking, cubemap, materials, modes, node_bake, preferences, uvmap, volumes
from .jobs import ModalJob
from .properties import (
    MAPPING_ITEMS,
    NODE_EXTENSION,
    AnalyseProperties,
    BakeProperties,
    BumpProperties,
    EnvironmentProperties,
    HypertextureProperties,
    MappingProperties,
    MaterialBakeProperties,
    SolidProperties,
    bump_settings,
    copy_param_values,
    mapping_options,
    param_values,
)


def _target_objects(context):
    """The objects an operator works on: those in Edit Mode, else the selected ones."""
    if context.mode == "EDIT_MESH":
        return list(context.objects_in_mode_unique_data)
    return list(context.selected_objects)


def _poll_mode(cls, context) -> bool:
    if context.mode not in ("OBJECT", "EDIT_MESH"):
        cls.poll_message_set("Works in Object Mode or mesh Edit Mode")
        return False
    return True


def _poll_meshes(cls, context) -> bool:
    if not _poll_mode(cls, context):
        return False
    objects = _target_objects(context)
    if not any(obj.type == "MESH" for obj in objects):
        cls.poll_message_set("Select a mesh object")
        return False
    return True


def _poll_bake(cls, context) -> bool:
    if context.mode != "OBJECT":
        cls.poll_message_set("Bake in Object Mode")
        return False
    return _poll_meshes(cls, context)


class TEXTURY_OT_map_uv(MappingProperties, ModalJob, bpy.types.Operator):
    """Compute a texture mapping into a UV map: exact formulas, unfolding, xatlas, or the best of them"""

    bl_idname = "textury.map_uv"
    bl_label = "Texture Mapping"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        return _poll_meshes(cls, context)

    def draw(self, context):
        from .panels import draw_mapping_options

        draw_mapping_options(self.layout, self, context)

    def _plan(self, context):
        """Everything read from Blender before the work starts (main thread only): ``returns (skipped
        objects, jobs, options, the image to show or None)``. The image is loaded and checked first, so a
        missing or broken one changes nothing."""
        objects = _target_objects(context)
        in_edit_mode = context.mode == "EDIT_MESH"
        # Names, not objects: a modal job finishes later, when an object may be gone.
        _, skipped = uvmap.mesh_objects(objects)
        options = mapping_options(self)
        image = materials.load_image(self.image) if self.image else None
        with modes.object_mode_data(context):
            jobs = uvmap.plan_mapping(objects, options, self.uv_layer, in_edit_mode)
        # AUTO judges overlaps at the finer of 2048 texels and the resolution the sidebar bakes at.
        sidebar = getattr(context.scene, "textury", None)
        bake_side = max(sidebar.resolution) if sidebar is not None else 0
        settings = uvmap.Compute(options, self.time_budget, max(distortion.OVERLAP_RESOLUTION, int(bake_side)))
        return skipped, jobs, settings, image.name if image is not None else None

    def _finish(self, context, skipped, jobs, computed, image_name):
        with modes.object_mode_data(context):
            results = uvmap.write_mapping(jobs, computed)
            present = [(bpy.data.objects.get(name), layer) for name, layer, _ in results]
            present = [(obj, layer) for obj, layer in present if obj is not None]
            image = bpy.data.images.get(image_name) if image_name else None
            if image is not None:
                for obj, layer in present:
                    materials.show_image(obj, image, layer, NODE_EXTENSION[self.wrap])
            if self.show_distortion:  # measured on the arrays and UVs just written, not read back
                for job, (uv, _) in zip(jobs, computed, strict=True):
                    obj = bpy.data.objects.get(job.object_name)
                    if obj is not None:
                        arrays = job.arrays
                        measured = distortion.measure(arrays.positions, arrays.corner_vert, arrays.face_start, uv,
                                                      mesh_edges=arrays.mesh_edges(), triangles=arrays.triangles())
                        analysis.write_colours(obj, measured, "STRETCH")
        label = dict((key, name) for key, name, _ in MAPPING_ITEMS)[self.mapping]
        for name, layer, report in results:
            self.report({"INFO"}, f"{label} mapping of '{name}' into '{layer}': {report.summary()}")
        if skipped:
            self.report({"WARNING"}, f"Skipped what is not a mesh: {', '.join(skipped)}")

    def execute(self, context):
        window_manager = context.window_manager
        try:
            skipped, jobs, settings, image = self._plan(context)
            window_manager.progress_begin(0, 1000)
            try:
                computed = uvmap.compute_mapping(jobs, settings,
                                                 lambda f: window_manager.progress_update(int(1000 * f)) or True)
            finally:
                window_manager.progress_end()
            self._finish(context, skipped, jobs, computed, image)
        except TexturyError as error:
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}
        return {"FINISHED"}

    def invoke(self, context, event):
        """Unwrapping and AUTO can take seconds: in a window they run on a worker thread, Esc cancels."""
        if context.window is None or self.mapping not in ("ATLAS", "AUTO"):
            return self.execute(context)
        try:
            skipped, jobs, settings, image = self._plan(context)
        except TexturyError as error:
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}
        return self.start_job(context, lambda progress: uvmap.compute_mapping(jobs, settings, progress),
                              lambda context, computed: self._finish(context, skipped, jobs, computed, image),
                              "Unwrapping" if self.mapping == "ATLAS" else "Trying mappings")


class TEXTURY_OT_solid_coords(SolidProperties, bpy.types.Operator):
    """Write solid-texture coordinates (x, y, z over the bounding box) into a corner attribute"""

    bl_idname = "textury.solid_coords"
    bl_label = "Solid Texture Coordinates"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        return _poll_meshes(cls, context)

    def execute(self, context):
        objects = _target_objects(context)
        try:
            with modes.object_mode_data(context):
                results = uvmap.solid_objects(objects, self.attribute)
        except TexturyError as error:
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}
        for name, corners in results:
            self.report({"INFO"}, f"Solid coordinates of '{name}' ({corners} corners) in '{self.attribute}'")
        return {"FINISHED"}


class BakeJob(ModalJob):
    """What the bake operators share: the preferences' defaults, one bake per selected object with its
    share of the progress, and execute (headless: in place) or invoke (in a window: on a worker thread,
    Esc cancels) around the operator's ``_jobs(context) -> (sources, work)`` and ``_finish``."""

    def _defaults(self):
        """A bake started from a menu (not from the panel, which passes its settings) takes the folder and
        resolution from the preferences, and its threads from them in any case; the folder is checked now,
        before any work."""
        prefs = preferences.current()
        if not self.properties.is_property_set("output_folder"):
            self.output_folder = prefs.output_folder
        if hasattr(self, "resolution") and not self.properties.is_property_set("resolution"):
            self.resolution = tuple(prefs.resolution)
        self._threads = prefs.threads or None
        self._folder = baking.resolve_folder(self.output_folder)

    @staticmethod
    def _work(sources, bake_one):
        """``returns work(progress)``: ``bake_one(source, progress)`` for each source in turn, each with its
        share of the progress."""
        def work(progress=None):
            results = []
            for index, source in enumerate(sources):
                def object_progress(fraction, index=index):
                    return True if progress is None else progress((index + fraction) / len(sources))

                results.append(bake_one(source, object_progress))
            return results
        return work

    def execute(self, context):
        window_manager = context.window_manager
        try:
            sources, work = self._jobs(context)
            window_manager.progress_begin(0, 1000)
            try:
                results = work(lambda fraction: window_manager.progress_update(int(1000 * fraction)) or True)
            finally:
                window_manager.progress_end()
            self._finish(context, sources, results)
        except TexturyError as error:
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}
        return {"FINISHED"}

    def invoke(self, context, event):
        """In a window, bake on a worker thread and keep the interface responsive; Esc cancels."""
        if context.window is None:
            return self.execute(context)
        try:
            sources, work = self._jobs(context)
        except TexturyError as error:
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}
        return self.start_job(context, work, lambda context, results: self._finish(context, sources, results),
                              "Baking")


class TEXTURY_OT_bake_solid(BakeProperties, BakeJob, bpy.types.Operator):
    """Bake a procedural solid texture into images through a UV map and wire them into the material"""

    bl_idname = "textury.bake_solid"
    bl_label = "Bake Solid Texture"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        return _poll_bake(cls, context)

    def draw(self, context):
        from .panels import draw_bake_options

        draw_bake_options(self.layout, self, context)

    def _jobs(self, context):
        """Everything read from Blender before the work starts (main thread only)."""
        self._defaults()
        normal = "NORMAL" in self.channels
        bake.check_request(self.resolution, self.supersample, self.margin, threads=self._threads,
                           channels=len(bake.CHANNELS) + (len(bake.NORMAL_CHANNELS) if normal else 0))
        self._settings = bump_settings(self).check() if normal else None
        if self.seed < -1:
            raise TexturyError(f"The seed is -1 (Perlin's own permutation) or a number from 0 up, not {self.seed}")
        if not self.channels:
            raise TexturyError("Choose at least one channel to bake")
        if self.params_from_scene:
            copy_param_values(context.scene.textury.params, self.params, procedural.TEXTURES, self.texture)
            self.params_from_scene = False
        params = param_values(self.params, procedural.TEXTURES, self.texture)
        procedural.TEXTURES[self.texture].resolve(params)
        times = baking.frame_times(self.animate, self.frame_start, self.frame_end, self.time_per_frame,
                                   self.time)
        meshes, _ = uvmap.mesh_objects(context.selected_objects)
        if not meshes:
            raise TexturyError("Select a mesh object to bake")
        space = self.normal_space if normal else None
        sources = [baking.read_bake_input(obj, self.uv_layer, space) for obj in meshes]
        seed = None if self.seed < 0 else self.seed
        channels = [c for c in baking.CHANNEL_FILES if c in self.channels]

        def bake_one(source, progress):
            return baking.bake_frames(
                source, self.texture, params, tuple(self.resolution), self.supersample, self.margin, times,
                self._folder, self.image_format, channels, progress, seed, self._threads,
                scale_mode=self.scale_mode, bump_settings=self._settings)

        return sources, self._work(sources, bake_one)

    def _finish(self, context, sources, results):
        for source, frames in zip(sources, results, strict=True):
            obj = bpy.data.objects.get(source.name)
            if obj is None:
                folder = Path(next(iter(frames[0][1].values()))).parent
                raise TexturyError(f"'{source.name}' was deleted while it baked; its images are in {folder}")
            _, files = frames[0]
            _, loaded = baking.wire_material(obj, files, self.uv_layer, bump_settings=self._settings)
            shown = next((loaded[channel] for channel in ("COLOR", "NORMAL", "HEIGHT", "SPECULAR", "ALPHA")
                          if channel in loaded), None)
            if shown is not None:
                context.scene.textury.last_image = shown.name
                materials.show_in_image_editors(context, shown)
            count = sum(len(f) for _, f in frames)
            self.report({"INFO"}, f"Baked {self.texture.lower()} for '{obj.name}': {count} files in "
                                  f"{Path(files[next(iter(files))]).parent}")


class TEXTURY_OT_bake_bump(BumpProperties, BakeJob, bpy.types.Operator):
    """Bake a height image laid out in a UV map into a normal map (what Blender's Bump node would shade) and
    wire it into the material"""

    bl_idname = "textury.bake_bump"
    bl_label = "Bake Height Image to Normal Map"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        return _poll_bake(cls, context)

    def draw(self, context):
        from .panels import draw_bump_options

        draw_bump_options(self.layout, self, context)

    def _jobs(self, context):
        """Everything read from Blender before the work starts (main thread only)."""
        self._defaults()
        bake.check_request(self.resolution, 1, self.margin, threads=self._threads, channels=len(bake.NORMAL_CHANNELS))
        self._settings = bump_settings(self).check()
        height = baking.read_height_image(self.height_image)
        meshes, _ = uvmap.mesh_objects(context.selected_objects)
        if not meshes:
            raise TexturyError("Select a mesh object to bake")
        sources = [baking.read_bake_input(obj, self.uv_layer, self.normal_space) for obj in meshes]
        stem = Path(bpy.path.abspath(self.height_image)).stem

        def bake_one(source, progress):
            return baking.bake_height(source, height, stem, self._settings, tuple(self.resolution), self.margin,
                                      self._folder, self.image_format, progress, self._threads)

        return sources, self._work(sources, bake_one)

    def _finish(self, context, sources, results):
        for source, made in zip(sources, results, strict=True):
            obj = bpy.data.objects.get(source.name)
            if obj is None:
                raise TexturyError(f"'{source.name}' was deleted while it baked; its normal map is {made['NORMAL']}")
            _, loaded = baking.wire_material(obj, made, self.uv_layer, bump_settings=self._settings)
            context.scene.textury.last_image = loaded["NORMAL"].name
            materials.show_in_image_editors(context, loaded["NORMAL"])
            self.report({"INFO"}, f"Baked the normal map of '{obj.name}' from '{Path(self.height_image).name}': "
                                  f"{made['NORMAL']}")

class TEXTURY_OT_bake_material(MaterialBakeProperties, BakeJob, bpy.types.Operator):
    """Bake the active material's own node tree (what feeds its Principled BSDF) into one map per input with
    NumPy, and give the object a copy of the material wired to the maps (the original is kept)"""

    bl_idname = "textury.bake_material"
    bl_label = "Bake Material"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        return _poll_bake(cls, context)

    def _jobs(self, context):
        """Everything read from Blender before the work starts (main thread only)."""
        self._defaults()
        meshes, _ = uvmap.mesh_objects(context.selected_objects)
        if not meshes:
            raise TexturyError("Select a mesh object to bake")
        plans = []
        fallback = self.fallback == "CYCLES"
        for obj in meshes:
            plan = node_bake.read_material(node_bake.check_object(obj))
            if plan.unsupported and not fallback:
                raise TexturyError(f"'{plan.material.name}' cannot be baked by Textury: {plan.problems()} "
                                   "(Unsupported Nodes: Bake with Cycles bakes those inputs with Cycles)")
            plans.append((obj.name, plan))
        channels = sum(3 if kind == "RGBA" else 1 for name, kind, _, _ in node_bake.INPUTS
                       for _, plan in plans if name in plan.targets)
        bake.check_request(self.resolution, self.supersample, self.margin, threads=self._threads,
                           channels=max(channels, 1))

        def bake_one(entry, progress):
            name, plan = entry
            return node_bake.bake_material(bpy.data.objects[name], plan, self.uv_layer, tuple(self.resolution),
                                           self.supersample, self.margin, self._folder, self.image_format, progress,
                                           self._threads, skip_unsupported=fallback)

        return plans, self._work(plans, bake_one)

    def _finish(self, context, plans, results):
        for (name, plan), written in zip(plans, results, strict=True):
            obj = bpy.data.objects.get(name)
            if obj is None:
                raise TexturyError(f"'{name}' was deleted while it baked; its maps are in {self._folder}")
            by_cycles = {}
            if plan.unsupported:
                by_cycles = node_bake.cycles_fallback(obj, plan, tuple(self.resolution), self.margin, self._folder,
                                                      self.image_format, self.uv_layer)
            copy = node_bake.wired_copy(obj, plan, {**written, **by_cycles}, self.uv_layer)
            said = f"Baked {', '.join(written) or 'nothing'} of '{plan.material.name}' for '{name}' with Textury"
            if by_cycles:
                said += f" and {', '.join(by_cycles)} with Cycles ({plan.problems()})"
            self.report({"INFO"}, f"{said}, into {self._folder}; '{copy.name}' shows them")


class TEXTURY_OT_build_cubemap(EnvironmentProperties, bpy.types.Operator):
    """Render the surroundings into a cube map from six 90-degree views, write the faces and an
    equirectangular map, and optionally light the World with it and make the active object a mirror"""

    bl_idname = "textury.build_cubemap"
    bl_label = "Build Cube Map"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        if context.mode != "OBJECT":
            cls.poll_message_set("Build cube maps in Object Mode")
            return False
        return True

    def draw(self, context):
        from .panels import draw_environment_options

        draw_environment_options(self.layout, self)

    def _start(self, context):
        self._request = cubemap.request_for(context, self, None)  # checked before any folder is made
        self._request.folder = baking.resolve_folder(self.output_folder)
        self._source = self._request.hidden if self.center == "ACTIVE" else None
        self._steps = cubemap.build_steps(context, self._request)

    def _finish(self, context, faces, written):
        settings = context.scene.textury
        equirect = written.get("equirect")
        active = context.active_object
        if self.set_world:
            if equirect is None:
                raise TexturyError("Lighting the World needs the equirectangular map: give it a width")
            cubemap.set_world(context.scene, equirect)
        if self.set_material:
            if equirect is None or active is None or active.type != "MESH":
                raise TexturyError("The mirror material needs the equirectangular map and an active mesh")
            cubemap.set_material(active, equirect)
        exclude = active if self.center == "ACTIVE" else None
        settings.env_fingerprint = cubemap.fingerprint(context.scene, self._request.centre, exclude)
        settings.env_equirect = str(equirect or "")
        settings.env_source = self._request.name
        folder = Path(next(iter(written.values()))).parent
        self.report({"INFO"}, f"Cube map of the surroundings of '{self._request.name}': {len(written)} files in "
                              f"{folder}")

    def execute(self, context):
        try:
            self._start(context)
            while True:
                try:
                    next(self._steps)
                except StopIteration as done:
                    faces, written = done.value
                    break
            self._finish(context, faces, written)
        except TexturyError as error:
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}
        return {"FINISHED"}

    def invoke(self, context, event):
        """In a window, one face per timer tick on the main thread (Blender renders there), with the
        progress in the status bar; Esc stops between faces and the scene is given back as it was."""
        if context.window is None:
            return self.execute(context)
        try:
            self._start(context)
        except TexturyError as error:
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}
        window_manager = context.window_manager
        self._timer = window_manager.event_timer_add(0.05, window=context.window)
        window_manager.progress_begin(0, 6)
        window_manager.modal_handler_add(self)
        return {"RUNNING_MODAL"}

    def _end_modal(self, context):
        context.window_manager.event_timer_remove(self._timer)
        context.window_manager.progress_end()
        if getattr(context, "workspace", None) is not None:
            context.workspace.status_text_set(None)

    def modal(self, context, event):
        if event.type == "ESC":
            self._steps.close()  # gives the scene back
            self._end_modal(context)
            self.report({"WARNING"}, "The cube map was cancelled; nothing was written")
            return {"CANCELLED"}
        if event.type != "TIMER":
            return {"PASS_THROUGH"}
        try:
            fraction = next(self._steps)
            context.window_manager.progress_update(int(round(6 * fraction)))
            if getattr(context, "workspace", None) is not None:
                context.workspace.status_text_set(f"Cube map: {round(6 * fraction)} of 6 faces   (Esc to cancel)")
            return {"RUNNING_MODAL"}
        except StopIteration as done:
            self._end_modal(context)
            try:
                self._finish(context, *done.value)
            except TexturyError as error:
                self.report({"ERROR"}, str(error))
                return {"CANCELLED"}
            return {"FINISHED"}
        except TexturyError as error:
            self._end_modal(context)
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}


class TEXTURY_OT_bake_hypertexture(HypertextureProperties, BakeJob, bpy.types.Operator):
    """Bake a hypertexture (fur, fire, moss, a soft shell) round the selected meshes into OpenVDB volumes
    and show each as a Volume object beside its mesh"""

    bl_idname = "textury.bake_hypertexture"
    bl_label = "Bake Hypertexture"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        if not _poll_bake(cls, context):
            return False
        reason = volumes.available()
        if reason is not None:
            cls.poll_message_set(reason)
            return False
        return True

    def draw(self, context):
        from .panels import draw_hypertexture_options

        draw_hypertexture_options(self.layout, self, context)

    def _jobs(self, context):
        """Everything read from Blender before the work starts (main thread only)."""
        reason = volumes.available()
        if reason is not None:
            raise TexturyError(reason)
        self._defaults()
        if self.params_from_scene:
            copy_param_values(context.scene.textury.hyper_params, self.hyper_params, hypertexture.HYPERTEXTURES,
                              self.hypertexture)
            self.params_from_scene = False
        params = hypertexture.HYPERTEXTURES[self.hypertexture].resolve(
            param_values(self.hyper_params, hypertexture.HYPERTEXTURES, self.hypertexture))
        self._values = params
        times = baking.frame_times(self.animate, self.frame_start, self.frame_end, self.time_per_frame, self.time)
        meshes, _ = uvmap.mesh_objects(context.selected_objects)
        if not meshes:
            raise TexturyError("Select a mesh object to grow a hypertexture on")
        sources = [(obj.name, volumes.read_triangles(obj)) for obj in meshes]

        def bake_one(source, progress):
            name, prepared = source
            return volumes.bake(bpy.data.objects[name], self.hypertexture, params, self.voxel_size, times,
                                self._folder, progress, self._threads, prepared)

        return sources, self._work(sources, bake_one)

    def _finish(self, context, sources, results):
        for (name, _), written in zip(sources, results, strict=True):
            obj = bpy.data.objects.get(name)
            if obj is None:
                raise TexturyError(f"'{name}' was deleted while it baked; its volume is {written[0][1]}")
            volume = volumes.add_volume(obj, self.hypertexture, written, self._values)
            self.report({"INFO"}, f"Baked {self.hypertexture.lower()} round '{name}' into {len(written)} .vdb "
                                  f"file(s) in {Path(written[0][1]).parent}, shown by '{volume.name}'")



class TEXTURY_OT_analyze(AnalyseProperties, ModalJob, bpy.types.Operator):
    """Measure the active object's UV map (distortion, flips, overlaps, seams) and every mapping Auto would try"""

    bl_idname = "textury.analyze"
    bl_label = "Analyse Mapping"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        if not _poll_mode(cls, context):
            return False
        obj = context.active_object
        if obj is None or obj.type != "MESH":
            cls.poll_message_set("Make a mesh object active")
            return False
        return True

    def _read(self, context):
        with modes.object_mode_data(context):
            return analysis.read(context.active_object, self.uv_layer)

    def _finish(self, context, result):
        settings = context.scene.textury
        settings.analysis_text = "\n".join(result.lines)
        settings.analysis_object = result.object_name
        obj = bpy.data.objects.get(result.object_name)
        if self.color_faces and result.measured is not None and obj is not None:
            with modes.object_mode_data(context):
                name = analysis.write_colours(obj, result.measured, self.metric)
            result.lines.append(f"Face colours in '{name}' ({self.metric.lower()})")
            settings.analysis_text = "\n".join(result.lines)
        for line in result.lines:
            self.report({"INFO"}, line.strip())

    def execute(self, context):
        try:
            arrays, layer, uv, seams = self._read(context)
            result = analysis.analyse(arrays, layer, uv, seams, self.candidates, self.time_budget)
            self._finish(context, result)
        except TexturyError as error:
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}
        return {"FINISHED"}

    def invoke(self, context, event):
        """Measuring a large layout and trying every mapping can take seconds: in a window it runs on a
        worker thread, Esc cancels."""
        if context.window is None:
            return self.execute(context)
        try:
            arrays, layer, uv, seams = self._read(context)
        except TexturyError as error:
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}
        candidates, budget = self.candidates, self.time_budget  # read here: the work runs on another thread
        return self.start_job(context, lambda progress: analysis.analyse(arrays, layer, uv, seams, candidates,
                                                                         budget, progress),
                              self._finish, "Analysing")


classes = (TEXTURY_OT_map_uv, TEXTURY_OT_solid_coords, TEXTURY_OT_analyze, TEXTURY_OT_bake_solid,
           TEXTURY_OT_bake_bump, TEXTURY_OT_bake_material, TEXTURY_OT_build_cubemap,
           TEXTURY_OT_bake_hypertexture)
