# SPDX-License-Identifier: GPL-3.0-or-later
"""The Textury tab in the 3D Viewport sidebar and the entries in Blender's own menus."""

import bpy

from ..core import procedural
from .properties import BAKE_KEYS, MAPPING_KEYS


def draw_mapping_options(layout, props, context):
    """The mapping options that apply to ``props.mapping``; shared by the sidebar and the redo panel."""
    layout.use_property_split = True
    layout.use_property_decorate = False
    layout.prop(props, "mapping")
    obj = context.object
    if obj is not None and obj.type == "MESH":
        layout.prop_search(props, "uv_layer", obj.data, "uv_layers")
    else:
        layout.prop(props, "uv_layer")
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
    if kind in ("UNFOLD", "XATLAS", "AUTO"):
        layout.prop(props, "respect_seams")
    if kind in ("XATLAS", "AUTO"):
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


def draw_bake_options(layout, props, context):
    """The bake options with the chosen texture's own parameters (drawn from its description)."""
    layout.use_property_split = True
    layout.use_property_decorate = False
    layout.prop(props, "texture")
    group = getattr(props.params, props.texture.lower())
    column = layout.column(align=True)
    for param in procedural.TEXTURES[props.texture].params:
        column.prop(group, param.name)
    layout.prop(props, "uv_layer")
    layout.prop(props, "resolution")
    layout.prop(props, "supersample")
    layout.prop(props, "margin")
    layout.prop(props, "channels")
    layout.prop(props, "seed")
    layout.prop(props, "animate")
    if props.animate:
        column = layout.column(align=True)
        column.prop(props, "frame_start")
        column.prop(props, "frame_end")
        layout.prop(props, "time_per_frame")
    else:
        layout.prop(props, "time")
    layout.prop(props, "output_folder")
    layout.prop(props, "image_format")


class TEXTURY_PT_mapping(bpy.types.Panel):
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Textury"
    bl_label = "Mapping"

    def draw(self, context):
        settings = context.scene.textury
        draw_mapping_options(self.layout, settings, context)
        operator = self.layout.operator("textury.map_uv", icon="UV")
        for key in MAPPING_KEYS:
            setattr(operator, key, getattr(settings, key))
        self.layout.separator()
        self.layout.prop(settings, "attribute")
        self.layout.operator("textury.solid_coords").attribute = settings.attribute


class TEXTURY_PT_solid(bpy.types.Panel):
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Textury"
    bl_label = "Solid Textures"

    def draw(self, context):
        settings = context.scene.textury
        draw_bake_options(self.layout, settings, context)
        operator = self.layout.operator("textury.bake_solid", icon="RENDER_STILL")
        for key in BAKE_KEYS:
            setattr(operator, key, getattr(settings, key))
        operator.params_from_scene = True


def draw_uv_menu(self, context):
    self.layout.separator()
    self.layout.operator("textury.map_uv", text="Textury Mapping")


MENUS = ((bpy.types.VIEW3D_MT_uv_map, draw_uv_menu),)

classes = (TEXTURY_PT_mapping, TEXTURY_PT_solid)
