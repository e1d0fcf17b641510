# SPDX-License-Identifier: GPL-3.0-or-later
"""Operators: each gathers its properties, calls one glue function, reports, and finishes or cancels."""

import bpy

from ..core.errors import TexturyError
from . import materials, modes, uvmap
from .properties import NODE_EXTENSION, MappingProperties, SolidProperties, mapping_options


def _target_objects(context):
    """The objects an operator works on: those in Edit Mode, else the selected ones."""
    if context.mode == "EDIT_MESH":
        return list(context.objects_in_mode_unique_data)
    return list(context.selected_objects)


def _poll_meshes(cls, context) -> bool:
    if context.mode not in ("OBJECT", "EDIT_MESH"):
        cls.poll_message_set("Works in Object Mode or mesh Edit Mode")
        return False
    objects = _target_objects(context)
    if not any(obj.type == "MESH" for obj in objects):
        cls.poll_message_set("Select a mesh object")
        return False
    return True


class TEXTURY_OT_map_uv(MappingProperties, bpy.types.Operator):
    """Compute a texture mapping into a UV map: exact formulas, with seam, pole and cap repair"""

    bl_idname = "textury.map_uv"
    bl_label = "Texture Mapping"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        return _poll_meshes(cls, context)

    def draw(self, context):
        from .panels import draw_mapping_options

        draw_mapping_options(self.layout, self, context)

    def execute(self, context):
        objects = _target_objects(context)
        in_edit_mode = context.mode == "EDIT_MESH"
        try:
            with modes.object_mode_data(context):
                results = uvmap.map_objects(objects, mapping_options(self), self.uv_layer, in_edit_mode)
                if self.image:
                    image = materials.load_image(self.image)
                    for name, layer, _ in results:
                        materials.show_image(bpy.data.objects[name], image, layer, NODE_EXTENSION[self.wrap])
        except TexturyError as error:
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}
        _, skipped = uvmap.mesh_objects(objects)
        label = self.mapping.title()
        for name, layer, report in results:
            self.report({"INFO"}, f"{label} mapping of '{name}' into '{layer}': {report.summary()}")
        if skipped:
            self.report({"WARNING"}, f"Skipped what is not a mesh: {', '.join(skipped)}")
        return {"FINISHED"}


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


classes = (TEXTURY_OT_map_uv, TEXTURY_OT_solid_coords)
