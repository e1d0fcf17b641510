# SPDX-License-Identifier: GPL-3.0-or-later
"""Property definitions shared by the operators (redo panel) and ``Scene.textury`` (the sidebar).

Each group of options is written once as a mixin of annotations; the operator and the settings group
both inherit it, so the panel, the redo panel and the batch job see the same names, defaults and limits.
"""

import bpy
from bpy.props import (
    BoolProperty,
    EnumProperty,
    FloatProperty,
    FloatVectorProperty,
    IntProperty,
    IntVectorProperty,
    PointerProperty,
    StringProperty,
)

from ..core.texture import bump, hypertexture, procedural
from ..core.uv import mapping

# Blender 4.5 and newer want paths that may start with "//" (the .blend's folder) to say so; 4.2 has no
# such option and accepts them anyway.
BLEND_RELATIVE = {"PATH_SUPPORTS_BLEND_RELATIVE"} if bpy.app.version >= (4, 5, 0) else set()

MAPPING_ITEMS = (
    ("PLANAR", "Planar", "Project along an axis onto the plane and fit the bounding box"),
    ("CYLINDRICAL", "Cylindrical", "Wrap around an axis: u by angle, v by height; caps as discs"),
    ("SPHERICAL", "Spherical", "Wrap around a centre: u by longitude, v by latitude"),
    ("CUBE", "Cube", "Project each face along the axis its normal points to"),
    ("UNFOLD", "Unfold", "Unroll the faces into the plane across shared edges, keeping every length"),
    ("ATLAS", "Atlas", "Cut into charts, flatten and pack them: by projection (Fast) or with xatlas"),
    ("AUTO", "Auto", "Try every mapping that fits, keep the least distorted, and say why"),
)
PRESET_ITEMS = (
    ("FAST", "Fast", "Charts of faces that look the same way, each projected flat: a fraction of a second, "
                     "more seams"),
    ("BALANCED", "Balanced", "xatlas with charts of a few hundred triangles"),
    ("QUALITY", "Quality", "xatlas's own defaults: fewer, larger charts and a tighter packing; slowest"),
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
    """The options of ``textury.map_uv``; see :class:`addon.core.uv.mapping.MappingOptions`."""

    mapping: EnumProperty(name="Mapping", items=MAPPING_ITEMS, default="CYLINDRICAL",
                          description="The texture mapping to compute")
    uv_layer: StringProperty(name="UV Map", default="",
                             description="UV map to write; created if missing. Empty: the active UV map")
    axis: EnumProperty(name="Axis", items=AXIS_ITEMS, default="Z",
                       description="Projection axis (planar) or the cylinder's and sphere's polar axis")
    origin: EnumProperty(name="Origin", items=ORIGIN_ITEMS, default="BOUNDS",
                         description="Centre of the cylindrical and spherical mappings")
    tiles_u: FloatProperty(name="Tiles U", default=1.0, soft_min=0.001, soft_max=64.0,
                           description="How many times the texture repeats along U")
    tiles_v: FloatProperty(name="Tiles V", default=1.0, soft_min=0.001, soft_max=64.0,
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
    image: StringProperty(name="Image", default="", subtype="FILE_PATH", options=BLEND_RELATIVE,
                          description="Optional image to show through the new UVs in the object's material")
    show_distortion: BoolProperty(name="Colour Distortion", default=False,
                                  description="After mapping, colour the faces by how much the new UV map "
                                  "stretches them (face attribute 'Textury Distortion')")
    unwrap_preset: EnumProperty(name="Atlas Preset", items=PRESET_ITEMS, default="FAST",
                                description="The Atlas engine: Fast (projection charts) or xatlas (Balanced, "
                                "Quality: slower, fewer seams); Auto tries xatlas only with Balanced or Quality")
    respect_seams: BoolProperty(name="Respect Seams", default=True,
                                description="Unfold and xatlas never cross edges marked as seams")
    time_budget: FloatProperty(name="Time Budget", default=20.0, soft_min=1.0, soft_max=300.0, unit="TIME_ABSOLUTE",
                               description="Auto: seconds it may spend trying mappings (xatlas is skipped "
                               "when it would not fit)")



MAPPING_KEYS = tuple(MappingProperties.__annotations__)


def mapping_options(props) -> mapping.MappingOptions:
    """The core options from anything holding the mapping properties (an operator or ``Scene.textury``)."""
    return mapping.MappingOptions(
        mapping="PLANAR" if props.mapping == "AUTO" else props.mapping, auto=props.mapping == "AUTO",
        axis=props.axis, origin=props.origin,
        uv_min=tuple(props.uv_min), uv_max=tuple(props.uv_max), tiles=(props.tiles_u, props.tiles_v),
        mirror_u=props.mirror_u, fix_seams=props.fix_seams, fix_poles=props.fix_poles,
        caps=props.caps, cube_atlas=props.cube_atlas, unwrap_preset=props.unwrap_preset,
        respect_seams=props.respect_seams,
    )


METRIC_ITEMS = (
    ("STRETCH", "Stretch", "How much the texture is stretched or squeezed (the larger of G and 1/g)"),
    ("ANGLE", "Angle", "How much angles change (G / g)"),
    ("AREA", "Area", "How much a face's share of the texture differs from its share of the surface"),
)


class AnalyseProperties:
    """The options of ``textury.analyze``."""

    uv_layer: StringProperty(name="UV Map", default="",
                             description="UV map to measure. Empty: the active UV map")
    candidates: BoolProperty(name="Try Mappings", default=True,
                             description="Also map the mesh every way Auto would (nothing is written) and "
                             "measure each")
    color_faces: BoolProperty(name="Colour Faces", default=False,
                              description="Write the UV map's distortion per face into the colour attribute "
                              "'Textury Distortion' and show it (blue none, green a quarter, red double; "
                              "magenta flipped, yellow overlapping)")
    metric: EnumProperty(name="Metric", items=METRIC_ITEMS, default="STRETCH",
                         description="What the face colours show")
    time_budget: FloatProperty(name="Time Budget", default=20.0, soft_min=1.0, soft_max=300.0, unit="TIME_ABSOLUTE",
                               description="Seconds the candidate mappings may take (xatlas is skipped when it "
                               "would not fit)")


class SolidProperties:
    """The options of ``textury.solid_coords``."""

    attribute: StringProperty(name="Attribute", default="SolidCoords",
                              description="Corner attribute that receives the (u, v, w) solid coordinates")


def _param_property(param):
    """The Blender property for one :class:`addon.core.texture.procedural.Param`."""
    label = param.name.replace("_", " ").title()
    if param.kind == "enum":
        items = tuple((item, item, f"{param.description}: {item}") for item in param.items)
        return EnumProperty(name=label, items=items, default=param.default, description=param.description)
    if param.kind == "color":
        return FloatVectorProperty(name=label, subtype="COLOR", size=3, default=param.default, soft_min=0.0,
                                   soft_max=1.0, description=param.description)
    # Soft limits only: the panel's sliders stop there, and a script's value out of range is refused with
    # the allowed range by the texture's own check instead of being clamped without a word.
    limits = {}
    if param.minimum is not None:
        limits["soft_min"] = param.minimum
    if param.maximum is not None:
        limits["soft_max"] = param.maximum
    if param.kind == "int":
        return IntProperty(name=label, default=param.default, description=param.description,
                           **{k: int(v) for k, v in limits.items()})
    return FloatProperty(name=label, default=param.default, description=param.description, **limits)


def _spec_groups(specs: dict, prefix: str, what: str):
    """One property group per spec (a texture or a hypertexture: its parameters as Blender properties) and
    the group holding one of each: ``returns ({name: group}, holder)``."""
    groups = {name: type(f"TEXTURY_PG_{prefix}{name.lower()}", (bpy.types.PropertyGroup,), {
        "__annotations__": {param.name: _param_property(param) for param in spec.params},
        "__doc__": spec.description}) for name, spec in specs.items()}
    holder = type(f"TEXTURY_PG_{what.replace(' ', '_')}_params", (bpy.types.PropertyGroup,), {
        "__annotations__": {
            name.lower(): PointerProperty(type=group, name=specs[name].label,
                                          description=f"The parameters of {specs[name].label}")
            for name, group in groups.items()},
        "__doc__": f"The parameters of every {what}",
    })
    return groups, holder


def param_values(params_group, specs: dict, name: str) -> dict:
    """The parameter values of spec ``name`` (a key of ``specs``) from the holder made by
    :func:`_spec_groups`, as plain Python."""
    group = getattr(params_group, name.lower())
    values = {}
    for param in specs[name].params:
        value = getattr(group, param.name)
        values[param.name] = tuple(value) if param.kind == "color" else value
    return values


def copy_param_values(source_group, target_group, specs: dict, name: str) -> None:
    """Copy the parameters of spec ``name`` between two holders made by :func:`_spec_groups`."""
    source, target = getattr(source_group, name.lower()), getattr(target_group, name.lower())
    for param in specs[name].params:
        setattr(target, param.name, getattr(source, param.name))


# One property group per procedural texture, generated from the texture descriptions in the core.
TEXTURE_GROUPS, TexturyTextureParams = _spec_groups(procedural.TEXTURES, "", "texture")


TEXTURE_ITEMS = tuple((name, spec.label, spec.description) for name, spec in procedural.TEXTURES.items())
FORMAT_ITEMS = (
    ("PNG8", "PNG 8-bit", "sRGB-encoded colour, 8 bits per channel"),
    ("PNG16", "PNG 16-bit", "sRGB-encoded colour, 16 bits per channel"),
    ("EXR_HALF", "EXR Half", "Linear OpenEXR, 16-bit float"),
    ("EXR_FLOAT", "EXR Float", "Linear OpenEXR, 32-bit float"),
)
CHANNEL_ITEMS = (
    ("COLOR", "Color", "Diffuse colour, wired into Base Color"),
    ("SPECULAR", "Specular", "Specular level, wired into Specular"),
    ("ALPHA", "Alpha", "Transparency, wired into Alpha"),
    ("HEIGHT", "Height", "The texture's height in [0, 1] (its pattern before the colours), as a data map"),
    ("NORMAL", "Normal", "The height as a bump in a normal map, wired through a Normal Map node into Normal"),
)
NORMAL_SPACE_ITEMS = (
    ("TANGENT", "Tangent Space", "Relative to the surface, in the UV map's MikkTSpace frame (for engines and "
                                 "deforming meshes)"),
    ("OBJECT", "Object Space", "In the object's own axes (rigid objects only)"),
)
GREEN_ITEMS = (
    ("OPENGL", "OpenGL (Y+)", "Green points along +V: Blender, glTF, Unity"),
    ("DIRECTX", "DirectX (Y-)", "Green points along -V: Unreal, DirectX engines; the file name ends in _normal_dx"),
)
# The normal map's options, shared by the solid bake and the height-image bake.
NORMAL_OPTIONS = {
    "bump_distance": FloatProperty(name="Bump Distance", default=0.1, soft_min=0.0, soft_max=10.0, unit="LENGTH",
                                   description="What the Bump node's Distance means at Strength 1: how far, in "
                                   "world units, a height of 1 stands out"),
    "normal_space": EnumProperty(name="Normal Space", items=NORMAL_SPACE_ITEMS, default="TANGENT",
                                 description="The frame the normal map's colours are in"),
    "normal_green": EnumProperty(name="Green Channel", items=GREEN_ITEMS, default="OPENGL",
                                 description="Which way the normal map's green channel points"),
}


SCALE_MODE_ITEMS = (
    ("OBJECT", "Object Units", "The texture's Scale counts features per unit of object space: parts of one size "
                               "look alike"),
    ("FIT", "Fit to Object", "The texture's Scale counts features along the object's longest side: a millimetre "
                             "part and a museum scan look alike"),
)


class BakeProperties:
    """The options of ``textury.bake_solid``."""

    texture: EnumProperty(name="Texture", items=TEXTURE_ITEMS, default="MARBLE",
                          description="The procedural solid texture to bake")
    scale_mode: EnumProperty(name="Scale", items=SCALE_MODE_ITEMS, default="OBJECT",
                             description="What the texture's Scale counts features across")
    params: PointerProperty(type=TexturyTextureParams, name="Parameters",
                            description="The parameters of every texture (the chosen one's are used)")
    uv_layer: StringProperty(name="UV Map", default="", description="UV map to bake through. Empty: the active one")
    resolution: IntVectorProperty(name="Resolution", size=2, default=(1024, 1024), soft_min=1, soft_max=16384,
                                  description="Width and height of the baked images in texels")
    supersample: IntProperty(name="Supersampling", default=1, soft_min=1, soft_max=8,
                             description="Samples per texel along each axis (anti-aliasing)")
    margin: IntProperty(name="Margin", default=16, soft_min=0, soft_max=1024,
                        description="Texels of padding around each UV island")
    channels: EnumProperty(name="Channels", items=CHANNEL_ITEMS, default={"COLOR"}, options={"ENUM_FLAG"},
                           description="Which maps to write and wire into the material")
    output_folder: StringProperty(name="Folder", default="//textures", subtype="DIR_PATH", options=BLEND_RELATIVE,
                                  description="Where the images are written ('//' is the .blend file's folder)")
    image_format: EnumProperty(name="Format", items=FORMAT_ITEMS, default="PNG8", description="File format")
    time: FloatProperty(name="Time", default=0.0, description="Time at which a still is baked")
    animate: BoolProperty(name="Image Sequence", default=False,
                          description="Bake every frame of the range into numbered files")
    frame_start: IntProperty(name="Start", default=1, soft_min=0, description="First frame of the sequence")
    frame_end: IntProperty(name="End", default=24, soft_min=0, description="Last frame of the sequence")
    time_per_frame: FloatProperty(name="Time per Frame", default=1.0 / 24.0, soft_min=0.0,
                                  description="How far the texture's time advances from frame to frame")
    seed: IntProperty(name="Seed", default=-1, soft_min=-1,
                      description="Noise permutation: -1 for Perlin's own, any other number reshuffles it")
    params_from_scene: BoolProperty(name="Sidebar Parameters", default=False, options={"HIDDEN", "SKIP_SAVE"},
                                    description="Take the texture's parameters from the sidebar settings")


BakeProperties.__annotations__.update(NORMAL_OPTIONS)
BAKE_KEYS = tuple(key for key in BakeProperties.__annotations__ if key not in ("params", "params_from_scene"))


def bump_settings(props):
    """The core's :class:`bump.BumpSettings` from anything holding :data:`NORMAL_OPTIONS`."""
    return bump.BumpSettings(props.bump_distance, props.normal_space, props.normal_green)


class BumpProperties:
    """The options of ``textury.bake_bump``: a height image through a UV map to a normal map."""

    height_image: StringProperty(name="Height Image", default="", subtype="FILE_PATH", options=BLEND_RELATIVE,
                                 description="A height image laid out in the UV map (any format OpenImageIO "
                                 "reads; a colour image counts by its luminance), read with Repeat and Linear")
    uv_layer: StringProperty(name="UV Map", default="", description="UV map the height image is laid out in. "
                             "Empty: the active one")


# The same resolution, margin and output as the solid bake, then the normal map's options.
BumpProperties.__annotations__.update({key: BakeProperties.__annotations__[key]
                                       for key in ("resolution", "margin", "output_folder", "image_format")})
BumpProperties.__annotations__.update(NORMAL_OPTIONS)
BUMP_KEYS = tuple(BumpProperties.__annotations__)


class MaterialBakeProperties:
    """The options of ``textury.bake_material``: the material's own node tree to maps."""

    uv_layer: StringProperty(name="UV Map", default="", description="UV map to bake through. Empty: the active one")
    fallback: EnumProperty(name="Unsupported Nodes", default="NONE", items=(
        ("NONE", "Stop", "Stop and name every node Textury cannot evaluate, and the input it feeds"),
        ("CYCLES", "Bake with Cycles", "Bake the inputs such nodes feed with Cycles (one sample) and the rest "
                                        "with Textury")), description="What to do with nodes Textury cannot evaluate")


# The same resolution, supersampling, margin and output as the solid bake.
MaterialBakeProperties.__annotations__.update({key: BakeProperties.__annotations__[key] for key in (
    "resolution", "supersample", "margin", "output_folder", "image_format")})
# What the sidebar hands the button: the solid bake's resolution, supersampling, margin, folder and format.
MATERIAL_KEYS = ("resolution", "supersample", "margin", "output_folder", "image_format")


HYPERTEXTURE_GROUPS, TexturyHypertextureParams = _spec_groups(hypertexture.HYPERTEXTURES, "hyper_", "hypertexture")
HYPERTEXTURE_ITEMS = tuple((name, spec.label, spec.description) for name, spec in hypertexture.HYPERTEXTURES.items())


class HypertextureProperties:
    """The options of ``textury.bake_hypertexture``."""

    hypertexture: EnumProperty(name="Hypertexture", items=HYPERTEXTURE_ITEMS, default="FUR",
                               description="What grows in the shell above the surface")
    hyper_params: PointerProperty(type=TexturyHypertextureParams, name="Parameters",
                                  description="The parameters of every hypertexture (the chosen one's are used)")
    voxel_size: FloatProperty(name="Voxel Size", default=0.02, soft_min=1e-4, soft_max=10.0, unit="LENGTH",
                              precision=4, description="The side of a voxel, in object units")


# The same frames, time, folder and parameter hand-over as the solid bake.
HypertextureProperties.__annotations__.update({key: BakeProperties.__annotations__[key] for key in (
    "animate", "frame_start", "frame_end", "time_per_frame", "time", "output_folder", "params_from_scene")})
HYPERTEXTURE_KEYS = tuple(key for key in HypertextureProperties.__annotations__
                          if key not in ("hyper_params", "params_from_scene"))


CENTER_ITEMS = (
    ("ACTIVE", "Active Object", "The centre of the active object's bounding box (the object is hidden from the "
                                "camera so it does not block its own view)"),
    ("CURSOR", "3D Cursor", "The 3D cursor"),
)
LAYOUT_ITEMS = (
    ("FACES", "Six Files", "One image per face: <name>_cube_+x, _-x, _+y, _-y, _+z, _-z"),
    ("CROSS_HORIZONTAL", "Horizontal Cross", "One 4 x 3 image: -x, -z, +x, +z in a row, +y above and -y below -z"),
    ("CROSS_VERTICAL", "Vertical Cross", "One 3 x 4 image: the horizontal cross with +z hung below -y"),
    ("STRIP", "Strip", "One 6 x 1 image: +x, -x, +y, -y, +z, -z"),
    ("ENGINE", "Engine (OpenGL)", "For game engines: the faces in OpenGL's order and orientation, as six files "
                                  "<name>_cube_gl_posx ... _negz and a 6 x 1 strip"),
)
ENV_FORMAT_ITEMS = (
    ("EXR_HALF", "EXR Half", "Linear OpenEXR, 16-bit float (light as it is: for lighting)"),
    ("EXR_FLOAT", "EXR Float", "Linear OpenEXR, 32-bit float"),
    ("HDR", "Radiance HDR", "Linear Radiance RGBE"),
    ("PNG8", "PNG 8-bit", "sRGB-encoded, clipped to 1 (for display)"),
    ("PNG16", "PNG 16-bit", "sRGB-encoded, clipped to 1"),
)


class EnvironmentProperties:
    """The options of ``textury.build_cubemap``."""

    center: EnumProperty(name="Centre", items=CENTER_ITEMS, default="ACTIVE",
                         description="Where the six views are rendered from")
    hide_active: BoolProperty(name="Hide Active Object", default=True,
                              description="Hide the active object from camera rays while the views render (it "
                              "still casts shadows and reflections)")
    resolution: IntProperty(name="Face Size", default=256, soft_min=8, soft_max=4096,
                            description="Pixels along each side of a cube face")
    samples: IntProperty(name="Samples", default=0, soft_min=0, soft_max=4096,
                         description="Render samples per pixel; 0: the scene's own")
    layout: EnumProperty(name="Layout", items=LAYOUT_ITEMS, default="FACES", description="How the faces are stored")
    equirect_width: IntProperty(name="Equirect Width", default=1024, soft_min=0, soft_max=16384,
                                description="Also write an equirectangular map this wide (and half as high), "
                                "as the World's Environment Texture reads it; 0: none")
    output_folder: StringProperty(name="Folder", default="//textures", subtype="DIR_PATH", options=BLEND_RELATIVE,
                                  description="Where the maps are written ('//' is the .blend file's folder)")
    image_format: EnumProperty(name="Format", items=ENV_FORMAT_ITEMS, default="EXR_HALF", description="File format")
    set_world: BoolProperty(name="Light the World", default=False,
                            description="Make the equirectangular map the World's Environment Texture")
    set_material: BoolProperty(name="Mirror Material", default=False,
                               description="Give the active object a material that shows the map by the "
                               "reflection vector (a perfect mirror of the surroundings)")


ENVIRONMENT_KEYS = tuple(EnvironmentProperties.__annotations__)
# The sidebar keeps them as env_<name>; the folder is the Output panel's, shared with the bakes.
ENVIRONMENT_SETTINGS = {key: f"env_{key}" for key in ENVIRONMENT_KEYS if key != "output_folder"}


def _merged_annotations(*groups) -> dict:
    merged = {}
    for group in groups:
        merged.update(group.__annotations__)
    return merged


class TexturySettings(bpy.types.PropertyGroup):
    """``Scene.textury``: what the sidebar shows and hands to the operators."""

    # Copied rather than inherited: Blender 4.2 crashes at exit after a PropertyGroup with mixin
    # annotations has been registered (operators with mixins are fine on every version).
    __annotations__ = {key: value for key, value in
                       _merged_annotations(MappingProperties, SolidProperties, BakeProperties).items()
                       if key != "params_from_scene"}
    __annotations__.update({
        "analysis_candidates": AnalyseProperties.__annotations__["candidates"],
        "analysis_color_faces": AnalyseProperties.__annotations__["color_faces"],
        "analysis_metric": AnalyseProperties.__annotations__["metric"],
        "analysis_text": StringProperty(name="Analysis", default="",
                                        description="The last analysis, line by line (shown in the panel)"),
        "analysis_object": StringProperty(name="Analysed Object", default="",
                                          description="The object the last analysis was of"),
        "height_image": BumpProperties.__annotations__["height_image"],
        **{setting: EnvironmentProperties.__annotations__[key] for key, setting in ENVIRONMENT_SETTINGS.items()},
        "hypertexture": HypertextureProperties.__annotations__["hypertexture"],
        "hyper_params": HypertextureProperties.__annotations__["hyper_params"],
        "voxel_size": HypertextureProperties.__annotations__["voxel_size"],
        "env_fingerprint": StringProperty(name="Environment Source", default="", options={"HIDDEN"},
                                          description="What the last cube map was rendered from (a hash)"),
        "env_equirect": StringProperty(name="Environment Map", default="", options={"HIDDEN"},
                                       description="The last cube map's equirectangular file"),
        "env_source": StringProperty(name="Environment Centre", default="", options={"HIDDEN"},
                                     description="The object (or 'cursor') the last cube map was rendered from"),
        "last_image": StringProperty(name="Last Bake", default="",
                                     description="The colour image the last bake wrote (previewed in Output)"),
    })




CLASSES = (*TEXTURE_GROUPS.values(), TexturyTextureParams, *HYPERTEXTURE_GROUPS.values(), TexturyHypertextureParams,
           TexturySettings)


def register():
    bpy.types.Scene.textury = PointerProperty(type=TexturySettings)


def unregister():
    del bpy.types.Scene.textury


