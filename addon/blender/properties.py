# SPDX-License-Identifier: GPL-3.0-or-later
"""Property definitions shared by the operators (redo panel) and ``Scene.textury`` (the sidebar).

Each group of options is written once as a mixin of annotations; the operator and the settings group
both inherit it, so the panel, the redo panel and the batch job see the same names, defaults and limits.
"""

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, FloatVectorProperty, PointerProperty, StringProperty

from ..core import mapping

MAPPING_ITEMS = (
    ("PLANAR", "Planar", "Project along an axis onto the plane and fit the bounding box"),
    ("CYLINDRICAL", "Cylindrical", "Wrap around an axis: u by angle, v by height; caps as discs"),
    ("SPHERICAL", "Spherical", "Wrap around a centre: u by longitude, v by latitude"),
    ("CUBE", "Cube", "Project each face along the axis its normal points to"),
)
AXIS_ITEMS = tuple((axis, axis, f"Along the object's local {axis} axis") for axis in mapping.AXES)
ORIGIN_ITEMS = (
    ("BOUNDS", "Bounds", "Cylinder: the bottom centre of the bounding box; sphere: its centre"),
    ("OBJECT", "Object Origin", "The object's origin"),
)
WRAP_ITEMS = (
    ("REPEAT", "Repeat", "Tile the texture beyond the unit square"),
    ("CLAMP", "Clamp", "Apply the texture once; its edge texels continue outside"),
    ("CLIP", "Clip", "Apply the texture once; transparent black outside"),
    ("MIRROR", "Mirror", "Tile the texture, flipping every other copy"),
)
# How each wrap mode maps to the Image Texture node's extension.
NODE_EXTENSION = {"REPEAT": "REPEAT", "CLAMP": "EXTEND", "CLIP": "CLIP", "MIRROR": "MIRROR"}


class MappingProperties:
    """The options of ``textury.map_uv``; see :class:`addon.core.mapping.MappingOptions`."""

    mapping: EnumProperty(name="Mapping", items=MAPPING_ITEMS, default="CYLINDRICAL",
                          description="The texture mapping to compute")
    uv_layer: StringProperty(name="UV Map", default="",
                             description="UV map to write; created if missing. Empty: the active UV map")
    axis: EnumProperty(name="Axis", items=AXIS_ITEMS, default="Z",
                       description="Projection axis (planar) or the cylinder's and sphere's polar axis")
    origin: EnumProperty(name="Origin", items=ORIGIN_ITEMS, default="BOUNDS",
                         description="Centre of the cylindrical and spherical mappings")
    tiles_u: FloatProperty(name="Tiles U", default=1.0, min=0.001, soft_max=64.0,
                           description="How many times the texture repeats along U")
    tiles_v: FloatProperty(name="Tiles V", default=1.0, min=0.001, soft_max=64.0,
                           description="How many times the texture repeats along V")
    wrap: EnumProperty(name="Wrap", items=WRAP_ITEMS, default="REPEAT",
                       description="What the image does outside the unit square")
    mirror_u: BoolProperty(name="Mirror U", default=False,
                           description="Run U anticlockwise seen from the axis' tip, so text reads "
                           "correctly from outside (the documented formula reads mirrored)")
    uv_min: FloatVectorProperty(name="Window Min", size=2, default=(0.0, 0.0),
                                description="Lower left corner of the UV window the mapping fills")
    uv_max: FloatVectorProperty(name="Window Max", size=2, default=(1.0, 1.0),
                                description="Upper right corner of the UV window the mapping fills")
    fix_seams: BoolProperty(name="Repair Seams", default=True,
                            description="Keep faces across the wrap whole by shifting their corners by one")
    fix_poles: BoolProperty(name="Repair Poles", default=True,
                            description="Give corners on the axis the U of their own face")
    caps: BoolProperty(name="Cap Discs", default=True,
                       description="Map a cylinder's end caps as discs in their own part of the UV square")
    cube_atlas: BoolProperty(name="Atlas", default=True,
                             description="Put each cube side in its own cell; off: every side on the whole square")
    image: StringProperty(name="Image", default="", subtype="FILE_PATH",
                          description="Optional image to show through the new UVs in the object's material")



MAPPING_KEYS = tuple(MappingProperties.__annotations__)


def mapping_options(props) -> mapping.MappingOptions:
    """The core options from anything holding the mapping properties (an operator or ``Scene.textury``)."""
    return mapping.MappingOptions(
        mapping=props.mapping, axis=props.axis, origin=props.origin,
        uv_min=tuple(props.uv_min), uv_max=tuple(props.uv_max), tiles=(props.tiles_u, props.tiles_v),
        mirror_u=props.mirror_u, fix_seams=props.fix_seams, fix_poles=props.fix_poles,
        caps=props.caps, cube_atlas=props.cube_atlas,
    )


class SolidProperties:
    """The options of ``textury.solid_coords``."""

    attribute: StringProperty(name="Attribute", default="SolidCoords",
                              description="Corner attribute that receives the (u, v, w) solid coordinates")


def _merged_annotations(*groups) -> dict:
    merged = {}
    for group in groups:
        merged.update(group.__annotations__)
    return merged


class TexturySettings(bpy.types.PropertyGroup):
    """``Scene.textury``: what the sidebar shows and hands to the operators."""

    # Copied rather than inherited: Blender 4.2 crashes at exit after a PropertyGroup with mixin
    # annotations has been registered (operators with mixins are fine on every version).
    __annotations__ = _merged_annotations(MappingProperties, SolidProperties)


def register():
    bpy.types.Scene.textury = PointerProperty(type=TexturySettings)


def unregister():
    del bpy.types.Scene.textury
