# SPDX-License-Identifier: GPL-3.0-or-later
"""The Textury tab in the 3D Viewport sidebar and the entries in Blender's own menus."""

from pathlib import Path

import bpy
from bl_operators.presets import AddPresetBase

from ..core.texture import procedural
from .properties import (
    BAKE_KEYS,
    BUMP_KEYS,
    ENVIRONMENT_SETTINGS,
    HYPERTEXTURE_KEYS,
    MAPPING_KEYS,
    MATERIAL_KEYS,
)

# The presets that ship with the extension, and where the ones an artist adds are kept.
PRESET_SUBDIR = "textury"
BUNDLED_PRESETS = Path(__file__).resolve().parents[1] / "presets" / PRESET_SUBDIR


def draw_uv_layer(layout, props, context):
    """The UV map field: a search among the active mesh's UV maps, or plain text without one."""
    obj = context.object
    if obj is not None and obj.type == "MESH":
        layout.prop_search(props, "uv_layer", obj.data, "uv_layers")
    else:
        layout.prop(props, "uv_layer")


def draw_mapping_options(layout, props, context):
    """The mapping options that apply to ``props.mapping``; shared by the sidebar and the redo panel."""
    layout.use_property_split = True
    layout.use_property_decorate = False
    layout.prop(props, "mapping")
    draw_uv_layer(layout, props, context)
    kind = props.mapping
    if kind in ("PLANAR", "CYLINDRICAL", "SPHERICAL"):
        layout.prop(props, "axis")
    if kind in ("CYLINDRICAL", "SPHERICAL"):
        layout.prop(props, "origin")
        layout.prop(props, "mirror_u")
        layout.prop(props, "fix_seams")
        layout.prop(props, "fix_poles")
    if kind == "CYLINDRICAL":
        layout.prop(props, "caps")
    if kind == "CUBE":
        layout.prop(props, "cube_atlas")
    if kind in ("UNFOLD", "ATLAS", "AUTO"):
        layout.prop(props, "respect_seams")
    if kind in ("ATLAS", "AUTO"):
        layout.prop(props, "unwrap_preset")
    if kind == "AUTO":
        layout.prop(props, "time_budget")
    column = layout.column(align=True)
    column.prop(props, "uv_min")
    column.prop(props, "uv_max")
    column = layout.column(align=True)
    column.prop(props, "tiles_u")
    column.prop(props, "tiles_v")
    layout.prop(props, "image")
    if props.image:
        layout.prop(props, "wrap")
    if hasattr(props, "show_distortion"):
        layout.prop(props, "show_distortion")


def draw_bake_options(layout, props, context, output=True):
    """The bake options with the chosen texture's own parameters (drawn from its description); the
    output options too unless the sidebar's Output panel shows them (``output=False``)."""
    layout.use_property_split = True
    layout.use_property_decorate = False
    layout.prop(props, "texture")
    layout.prop(props, "scale_mode")
    draw_params(layout, getattr(props.params, props.texture.lower()), procedural.TEXTURES[props.texture].params)
    draw_uv_layer(layout, props, context)
    layout.prop(props, "resolution")
    layout.prop(props, "supersample")
    layout.prop(props, "margin")
    layout.prop(props, "channels")
    if "NORMAL" in props.channels:
        draw_normal_options(layout, props)
    layout.prop(props, "seed")
    draw_time(layout, props)
    if output:
        draw_output_options(layout, props)


def draw_params(layout, group, params):
    """A texture's or a hypertexture's own parameters (drawn from its description), in one column."""
    column = layout.column(align=True)
    for param in params:
        column.prop(group, param.name)


def draw_time(layout, props):
    """The still's time, or the frame range of an image or volume sequence."""
    layout.prop(props, "animate")
    if props.animate:
        column = layout.column(align=True)
        column.prop(props, "frame_start")
        column.prop(props, "frame_end")
        layout.prop(props, "time_per_frame")
    else:
        layout.prop(props, "time")


def draw_normal_options(layout, props):
    """How a normal map is made: the bump's distance, its space and its green channel."""
    column = layout.column(align=True)
    column.prop(props, "bump_distance")
    column.prop(props, "normal_space")
    column.prop(props, "normal_green")


def draw_bump_options(layout, props, context, output=True):
    """The height-image bake's options: the image, the UV map it is laid out in, size and normal map."""
    layout.use_property_split = True
    layout.use_property_decorate = False
    layout.prop(props, "height_image")
    draw_uv_layer(layout, props, context)
    layout.prop(props, "resolution")
    layout.prop(props, "margin")
    draw_normal_options(layout, props)
    if output:
        draw_output_options(layout, props)


def draw_output_options(layout, props):
    """Where and how baked images are written."""
    layout.prop(props, "output_folder")
    layout.prop(props, "image_format")


def _pass(operator, settings, keys):
    """Hand the sidebar's settings to the operator button, so the redo panel starts from them."""
    for key in keys:
        setattr(operator, key, getattr(settings, key))
    return operator


class TexturyPanel:
    """What every Textury sidebar panel shares: the 3D Viewport's sidebar, the Textury tab."""

    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Textury"


class TexturyPresetPanel(TexturyPanel):
    """A Textury panel with the presets menu in its header."""

    def draw_header_preset(self, context):
        self.layout.menu("TEXTURY_MT_presets", text="", icon="PRESET")


class TEXTURY_MT_presets(bpy.types.Menu):
    """Settings for common jobs: the ones Textury ships and the ones you add"""

    bl_label = "Presets"
    preset_subdir = PRESET_SUBDIR
    preset_operator = "script.execute_preset"
    preset_add_operator = "textury.preset_add"

    def draw(self, context):
        user = bpy.utils.user_resource("SCRIPTS", path=str(Path("presets") / PRESET_SUBDIR))
        self.path_menu([str(BUNDLED_PRESETS), user], self.preset_operator,
                       props_default={"menu_idname": self.bl_idname}, add_operator=self.preset_add_operator,
                       filter_ext=lambda ext: ext.lower() == ".py")


class TEXTURY_OT_preset_add(AddPresetBase, bpy.types.Operator):
    """Keep the current Textury settings as a preset, or remove the chosen preset"""

    bl_idname = "textury.preset_add"
    bl_label = "Add Textury Preset"
    preset_menu = "TEXTURY_MT_presets"
    preset_subdir = PRESET_SUBDIR
    preset_defines = ["settings = bpy.context.scene.textury"]
    preset_values = [f"settings.{key}" for key in (*MAPPING_KEYS, *BAKE_KEYS) if key != "image"]


class TEXTURY_PT_mapping(TexturyPresetPanel, bpy.types.Panel):
    bl_label = "Mapping"
    bl_order = 0

    def draw(self, context):
        settings = context.scene.textury
        draw_mapping_options(self.layout, settings, context)
        _pass(self.layout.operator("textury.map_uv", icon="UV"), settings, MAPPING_KEYS)
        self.layout.separator()
        self.layout.prop(settings, "attribute")
        self.layout.operator("textury.solid_coords").attribute = settings.attribute


class TEXTURY_PT_analyse(TexturyPanel, bpy.types.Panel):
    bl_label = "Analyse"
    bl_order = 1
    bl_options = {"DEFAULT_CLOSED"}

    def draw(self, context):
        layout = self.layout
        settings = context.scene.textury
        layout.use_property_split = True
        layout.prop(settings, "analysis_candidates")
        layout.prop(settings, "analysis_color_faces")
        if settings.analysis_color_faces:
            layout.prop(settings, "analysis_metric")
        operator = layout.operator("textury.analyze", icon="VIEWZOOM")
        operator.candidates = settings.analysis_candidates
        operator.color_faces = settings.analysis_color_faces
        operator.metric = settings.analysis_metric
        obj = context.active_object
        if settings.analysis_text and obj is not None and obj.name == settings.analysis_object:
            column = layout.column(align=True)
            for line in settings.analysis_text.splitlines():
                column.label(text=line)


class TEXTURY_PT_solid(TexturyPresetPanel, bpy.types.Panel):
    bl_label = "Solid Textures"
    bl_order = 2

    def draw(self, context):
        settings = context.scene.textury
        draw_bake_options(self.layout, settings, context, output=False)
        operator = _pass(self.layout.operator("textury.bake_solid", icon="RENDER_STILL"), settings, BAKE_KEYS)
        operator.params_from_scene = True


class TEXTURY_PT_bump(TexturyPanel, bpy.types.Panel):
    bl_label = "Height Image to Normal Map"
    bl_parent_id = "TEXTURY_PT_solid"
    bl_options = {"DEFAULT_CLOSED"}

    def draw(self, context):
        settings = context.scene.textury
        draw_bump_options(self.layout, settings, context, output=False)
        _pass(self.layout.operator("textury.bake_bump", icon="RENDER_STILL"), settings, BUMP_KEYS)


class TEXTURY_PT_material(TexturyPanel, bpy.types.Panel):
    bl_label = "Material to Maps"
    bl_parent_id = "TEXTURY_PT_solid"
    bl_options = {"DEFAULT_CLOSED"}

    def draw(self, context):
        settings = context.scene.textury
        self.layout.label(text="The active material's own nodes, one map per input, with NumPy")
        _pass(self.layout.operator("textury.bake_material", icon="RENDER_STILL"), settings, MATERIAL_KEYS)


def draw_environment_options(layout, props, prefix=""):
    """The cube map's options (``prefix`` 'env_' for the sidebar's copies of them)."""
    layout.use_property_split = True
    layout.use_property_decorate = False
    layout.prop(props, f"{prefix}center")
    if getattr(props, f"{prefix}center") == "ACTIVE":
        layout.prop(props, f"{prefix}hide_active")
    for key in ("resolution", "samples", "layout", "equirect_width"):
        layout.prop(props, f"{prefix}{key}")
    if not prefix:
        layout.prop(props, "output_folder")
    layout.prop(props, f"{prefix}image_format")
    layout.prop(props, f"{prefix}set_world")
    layout.prop(props, f"{prefix}set_material")


def environment_status(context) -> str:
    """What the Environment panel says about the last cube map: none, up to date, or stale."""
    from . import cubemap, mesh_io  # noqa: PLC0415

    settings = context.scene.textury
    if not settings.env_fingerprint:
        return "No cube map built yet"
    source = bpy.data.objects.get(settings.env_source)
    if settings.env_source == "cursor":
        centre, exclude = context.scene.cursor.location, None
    elif source is not None:
        centre, exclude = mesh_io.world_centre(source), source
    else:
        return f"Stale: '{settings.env_source}' is gone"
    if cubemap.fingerprint(context.scene, centre, exclude) == settings.env_fingerprint:
        return f"Up to date (around '{settings.env_source}')"
    return f"Stale: the scene around '{settings.env_source}' changed since it was built"


class TEXTURY_PT_environment(TexturyPanel, bpy.types.Panel):
    bl_label = "Environment"
    bl_order = 3

    def draw(self, context):
        settings = context.scene.textury
        draw_environment_options(self.layout, settings, prefix="env_")
        status = environment_status(context)
        self.layout.label(text=status, icon="ERROR" if status.startswith("Stale") else "WORLD")
        text = "Rebuild Cube Map" if status.startswith("Stale") else "Build Cube Map"
        operator = self.layout.operator("textury.build_cubemap", text=text, icon="WORLD")
        for key, setting in ENVIRONMENT_SETTINGS.items():
            setattr(operator, key, getattr(settings, setting))
        operator.output_folder = settings.output_folder


def draw_hypertexture_options(layout, props, context):
    """The hypertexture, its own parameters (drawn from its description), the voxel size and the frames."""
    from ..core.texture import hypertexture  # noqa: PLC0415

    layout.use_property_split = True
    layout.use_property_decorate = False
    layout.prop(props, "hypertexture")
    draw_params(layout, getattr(props.hyper_params, props.hypertexture.lower()),
                hypertexture.HYPERTEXTURES[props.hypertexture].params)
    layout.prop(props, "voxel_size")
    draw_time(layout, props)


class TEXTURY_PT_hypertexture(TexturyPanel, bpy.types.Panel):
    bl_label = "Hypertexture"
    bl_order = 4
    bl_options = {"DEFAULT_CLOSED"}

    def draw(self, context):
        from . import volumes  # noqa: PLC0415

        settings = context.scene.textury
        reason = volumes.available()
        if reason is not None:
            self.layout.label(text=reason, icon="ERROR")
            return
        draw_hypertexture_options(self.layout, settings, context)
        operator = self.layout.operator("textury.bake_hypertexture", icon="OUTLINER_DATA_VOLUME")
        for key in HYPERTEXTURE_KEYS:
            setattr(operator, key, getattr(settings, key))
        operator.params_from_scene = True


class TEXTURY_PT_output(TexturyPanel, bpy.types.Panel):
    bl_label = "Output"
    bl_order = 5

    def draw(self, context):
        settings = context.scene.textury
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        draw_output_options(layout, settings)
        image = bpy.data.images.get(settings.last_image) if settings.last_image else None
        if image is not None:
            layout.label(text=f"Last bake: {image.name} ({image.size[0]} x {image.size[1]})", icon="IMAGE_DATA")
            preview = image.preview_ensure() if hasattr(image, "preview_ensure") else None
            preview = preview or image.preview
            if preview is not None:
                layout.template_icon(icon_value=preview.icon_id, scale=8.0)


class TEXTURY_MT_object(bpy.types.Menu):
    """Textury's tools for the selected objects"""

    bl_label = "Textury"

    def draw(self, context):
        layout = self.layout
        layout.operator("textury.map_uv", icon="UV")
        layout.operator("textury.analyze", icon="VIEWZOOM")
        layout.operator("textury.solid_coords")
        layout.operator("textury.bake_solid", icon="RENDER_STILL")
        layout.operator("textury.bake_bump")
        layout.operator("textury.bake_material")
        layout.operator("textury.build_cubemap", icon="WORLD")
        layout.operator("textury.bake_hypertexture")


def draw_uv_menu(self, context):
    self.layout.separator()
    self.layout.operator("textury.map_uv", text="Textury Mapping")


def draw_object_menu(self, context):
    self.layout.separator()
    self.layout.menu("TEXTURY_MT_object")


MENUS = ((bpy.types.VIEW3D_MT_uv_map, draw_uv_menu), (bpy.types.VIEW3D_MT_object, draw_object_menu))

classes = (TEXTURY_MT_presets, TEXTURY_OT_preset_add, TEXTURY_MT_object, TEXTURY_PT_mapping, TEXTURY_PT_analyse,
           TEXTURY_PT_solid, TEXTURY_PT_bump, TEXTURY_PT_material, TEXTURY_PT_environment, TEXTURY_PT_hypertexture,
           TEXTURY_PT_output)
