# SPDX-License-Identifier: GPL-3.0-or-later
"""Material and node set-up: show an image through a named UV map with the matching extension mode."""

import os

import bpy

from ..core.errors import TexturyError

IMAGE_NODE = "Textury Image"
UV_NODE = "Textury UV"


def load_image(path: str, colorspace: str = "sRGB"):
    """The Blender image for ``path`` (reused when already loaded); a clear error when it cannot be read, and
    then no image is left behind."""
    absolute = bpy.path.abspath(path)
    if not os.path.isfile(absolute):
        raise TexturyError(f"The image '{path}' does not exist")
    before = set(bpy.data.images)
    try:
        image = bpy.data.images.load(absolute, check_existing=True)
    except RuntimeError as error:
        raise TexturyError(f"The image '{path}' could not be read: {str(error).strip()}") from None
    if image.size[0] == 0 or image.size[1] == 0:  # loaded lazily: a file Blender cannot decode has no pixels
        if image not in before:
            bpy.data.images.remove(image)
        raise TexturyError(f"The image '{path}' could not be read (it has no pixels)")
    image.colorspace_settings.name = colorspace
    return image


def principled(material):
    """The material's Principled BSDF node, or None."""
    for node in material.node_tree.nodes:
        if node.type == "BSDF_PRINCIPLED":
            return node
    return None


def ensure_material(obj):
    """The object's active material, with nodes and a Principled BSDF; a new one when it has none."""
    material = obj.active_material
    if material is None:
        material = bpy.data.materials.new(name=f"{obj.name} Textury")
        if obj.data.materials:
            obj.material_slots[obj.active_material_index].material = material
        else:
            obj.data.materials.append(material)
    return ensure_principled(material)


def ensure_principled(material):
    """``material`` with nodes and a Principled BSDF wired to its output (one is added when it has none)."""
    if material.node_tree is None:
        material.use_nodes = True
    tree = material.node_tree
    if principled(material) is None:
        output = next((n for n in tree.nodes if n.type == "OUTPUT_MATERIAL"), None)
        if output is None:
            output = tree.nodes.new("ShaderNodeOutputMaterial")
        bsdf = tree.nodes.new("ShaderNodeBsdfPrincipled")
        bsdf.location = (output.location.x - 300, output.location.y)
        tree.links.new(bsdf.outputs["BSDF"], output.inputs["Surface"])
    return material


def object_materials(obj) -> list:
    """Every material of the object (each once, each with a Principled BSDF), the active one made if none."""
    ensure_material(obj)
    found = []
    for slot in obj.material_slots:
        if slot.material is not None and slot.material not in found:
            found.append(ensure_principled(slot.material))
    return found


def target_materials(obj, every_material: bool):
    """``(active, targets)``: the object's active material (made if none) and the materials a change goes
    to, the active one alone or with ``every_material`` every one (see :func:`object_materials`)."""
    chosen = ensure_material(obj)
    return chosen, (object_materials(obj) if every_material else [chosen])


EMISSION_SOCKETS = ("Emission Color", "Emission")  # 4.0 and newer; before
EMISSION_NODE = "Textury Emission"


def _socket(sockets, identifier):
    return next(socket for socket in sockets if socket.identifier == identifier)


def show_in_emission(bsdf, texture_node) -> bool:
    """Where the Principled BSDF glows (an emissive glTF material: Emission Strength above 0 with a colour
    that is not black, or a linked colour), let it glow with its own colour times ``texture_node``'s,
    through a Multiply node between them: the new texture shows where the material glowed and nowhere
    else. A white glow (the white silhouette of an emissive glTF material) shows the texture; an emission
    map keeps its dark parts dark, and a glTF export keeps it as the emissive texture (Blender's exporter
    takes the first of two multiplied images, and a colour times an image as the factor and the image).
    A second call reuses the node. ``returns`` whether it did."""
    socket = next((bsdf.inputs[name] for name in EMISSION_SOCKETS if name in bsdf.inputs), None)
    strength = bsdf.inputs.get("Emission Strength")
    if socket is None or strength is None or strength.default_value <= 0:
        return False
    tree = bsdf.id_data
    multiply = tree.nodes.get(EMISSION_NODE)
    ours = multiply is not None and socket.is_linked and socket.links[0].from_node == multiply
    if not ours:
        if not socket.is_linked and max(socket.default_value[:3]) <= 0:
            return False
        if multiply is None:
            multiply = tree.nodes.new("ShaderNodeMix")
            multiply.name = multiply.label = EMISSION_NODE
            multiply.data_type, multiply.blend_type = "RGBA", "MULTIPLY"
            _socket(multiply.inputs, "Factor_Float").default_value = 1.0
            multiply.location = (bsdf.location.x - 200, bsdf.location.y - 500)
        glow = _socket(multiply.inputs, "A_Color")
        if socket.is_linked:
            tree.links.new(socket.links[0].from_socket, glow)
        else:
            glow.default_value = socket.default_value[:]
        tree.links.new(_socket(multiply.outputs, "Result_Color"), socket)
    tree.links.new(texture_node.outputs["Color"], _socket(multiply.inputs, "B_Color"))
    return True


def show_image(obj, image, uv_layer: str, extension: str, socket: str = "Base Color", every_material=False):
    """Wire ``image`` through the UV map ``uv_layer`` into the Principled BSDF's ``socket``: the active
    material's, or with ``every_material`` every material's (and into the emission where it glows, see
    :func:`show_in_emission`).

    Reuses Textury's own nodes on a second call; never removes the user's nodes. ``extension`` is the
    Image Texture node's mode: 'REPEAT', 'EXTEND', 'CLIP' or 'MIRROR'. ``returns`` the active material.
    """
    chosen, targets = target_materials(obj, every_material)
    for material in targets:
        tree = material.node_tree
        bsdf = principled(material)
        texture = tree.nodes.get(IMAGE_NODE) or tree.nodes.new("ShaderNodeTexImage")
        texture.name = texture.label = IMAGE_NODE
        texture.image = image
        texture.extension = extension
        texture.location = (bsdf.location.x - 320, bsdf.location.y)
        uv_node = tree.nodes.get(UV_NODE) or tree.nodes.new("ShaderNodeUVMap")
        uv_node.name = uv_node.label = UV_NODE
        uv_node.uv_map = uv_layer
        uv_node.location = (texture.location.x - 220, texture.location.y)
        tree.links.new(uv_node.outputs["UV"], texture.inputs["Vector"])
        tree.links.new(texture.outputs["Color"], bsdf.inputs[socket])
        if every_material:
            show_in_emission(bsdf, texture)
    return chosen


def show_in_image_editors(context, image) -> int:
    """Show ``image`` in every Image Editor of the current screen (none headless): ``returns`` how many."""
    screen = getattr(context, "screen", None)
    shown = 0
    for area in screen.areas if screen is not None else ():
        if area.type == "IMAGE_EDITOR":
            area.spaces.active.image = image
            shown += 1
    return shown


NORMAL_MAP_NODE = "Textury Normal Map"
GREEN_FLIP_NODES = ("Textury Split Normal", "Textury Flip Green", "Textury Join Normal")


def wire_normal_map(tree, image_node, bsdf, uv_map: str, space: str, directx: bool) -> None:
    """Image (Non-Color) -> Normal Map node (``space`` 'TANGENT' through ``uv_map``, or 'OBJECT') -> the
    Principled BSDF's Normal. A DirectX map (green down) passes through ``g -> 1 - g`` first, so Blender
    shades it as it shades an OpenGL one. Textury's own nodes are reused on a second call."""
    normal_map = tree.nodes.get(NORMAL_MAP_NODE) or tree.nodes.new("ShaderNodeNormalMap")
    normal_map.name = normal_map.label = NORMAL_MAP_NODE
    normal_map.space = space
    normal_map.uv_map = uv_map if space == "TANGENT" else ""
    normal_map.location = (image_node.location.x + 160, image_node.location.y - 120)
    colour = image_node.outputs["Color"]
    if directx:
        split, flip, join = (tree.nodes.get(name) or tree.nodes.new(kind) for name, kind in zip(
            GREEN_FLIP_NODES, ("ShaderNodeSeparateColor", "ShaderNodeMath", "ShaderNodeCombineColor"), strict=True))
        for node, name in zip((split, flip, join), GREEN_FLIP_NODES, strict=True):
            node.name = node.label = name
        flip.operation = "SUBTRACT"
        flip.inputs[0].default_value = 1.0
        tree.links.new(colour, split.inputs["Color"])
        tree.links.new(split.outputs[0], join.inputs[0])
        tree.links.new(split.outputs[1], flip.inputs[1])
        tree.links.new(flip.outputs["Value"], join.inputs[1])
        tree.links.new(split.outputs[2], join.inputs[2])
        colour = join.outputs["Color"]
    else:
        for name in GREEN_FLIP_NODES:
            if name in tree.nodes:
                tree.nodes.remove(tree.nodes[name])
    tree.links.new(colour, normal_map.inputs["Color"])
    tree.links.new(normal_map.outputs["Normal"], bsdf.inputs["Normal"])


def node_material(name: str):
    """The material ``name`` (made if missing) with an empty node tree, for Textury's own materials (the
    mirror, the volumes) that are rebuilt whole on every bake."""
    material = bpy.data.materials.get(name) or bpy.data.materials.new(name)
    if material.node_tree is None:
        material.use_nodes = True
    material.node_tree.nodes.clear()
    return material
