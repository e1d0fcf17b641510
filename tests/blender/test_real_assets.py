# SPDX-License-Identifier: GPL-3.0-or-later
"""Real meshes nobody here made (tests/corpus: scans, sculpts, CAD parts, engine glTF files) through
Auto, the Fast and Balanced atlases and the batch pipeline, each layout checked by an independent test
of its own: faces rasterised at 2048 x 2048 texel centres, not the exact search the product uses."""

import subprocess
import sys
from pathlib import Path

import bpy
import numpy as np
import pytest

from addon.blender import pipeline
from addon.core.texture import raster
from tests.blender.helpers import loop_triangles, select_only, slow_arrays, uv_of

ROOT = Path(__file__).resolve().parents[2]
CORPUS = ROOT / "tests" / "corpus"
MESHES = sorted(p.name for p in CORPUS.glob("*") if p.suffix in (".obj", ".glb"))
CHECK = 2048



def independent_problems(mesh, layer: str) -> dict:
    """Flipped, collapsed and overlapping faces of a UV map, found without the product's own measures:
    Blender's own triangles of each face (``loop_triangles``, as it renders them), their signed areas by
    the shoelace formula (slivers left out), and overlaps as texel centres of a 2048 x 2048 grid over
    the layout's square covered by two faces (the bake's rasteriser)."""
    arrays = slow_arrays(mesh)
    uv = uv_of(mesh, layer).astype(np.float64)
    sizes = np.diff(np.r_[arrays.face_start, len(arrays.corner_vert)])
    corners = loop_triangles(mesh)
    face_of = np.empty(len(mesh.loop_triangles), dtype=np.int32)
    mesh.loop_triangles.foreach_get("polygon_index", face_of)
    face_of = face_of.astype(np.int64)
    tri_uv = uv[corners]
    points = arrays.positions[arrays.corner_vert[corners]].astype(np.float64)
    surface = 0.5 * np.linalg.norm(np.cross(points[:, 1] - points[:, 0], points[:, 2] - points[:, 0]), axis=1)
    d1, d2 = tri_uv[:, 1] - tri_uv[:, 0], tri_uv[:, 2] - tri_uv[:, 0]
    area = 0.5 * (d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0])
    share = np.abs(area).sum() / surface.sum()
    # A triangle holding under a millionth of its face's surface (a sliver of corners all but in a row)
    # shows nothing, and single-precision UVs cannot hold the sign of its area.
    shown = surface > 1e-6 * np.bincount(face_of, surface, len(sizes))[face_of]
    collapsed = shown & (np.abs(area) < 1e-6 * surface * share)
    flipped = shown & (area < 0) & ~collapsed
    low = tri_uv.reshape(-1, 2).min(axis=0)
    side = np.ptp(tri_uv.reshape(-1, 2), axis=0).max()
    owner = np.full(CHECK * CHECK, -1)
    overlapping = np.zeros(len(sizes), dtype=bool)
    for fragments in raster.iter_fragments((tri_uv - low) / side * (1 - 1e-9), (CHECK, CHECK)):
        face = face_of[fragments.triangle]
        seen = owner[fragments.texel]
        clash = (seen >= 0) & (seen != face)
        overlapping[face[clash]] = overlapping[seen[clash]] = True
        owner[fragments.texel] = face
        # Two faces on one texel within this chunk.
        order = np.argsort(fragments.texel, kind="stable")
        texel, chunk_face = fragments.texel[order], face[order]
        same = (texel[1:] == texel[:-1]) & (chunk_face[1:] != chunk_face[:-1])
        overlapping[chunk_face[1:][same]] = overlapping[chunk_face[:-1][same]] = True
    return {"flipped": int(np.count_nonzero(np.bincount(face_of, flipped, len(sizes)))),
            "collapsed": int(np.count_nonzero(np.bincount(face_of, collapsed, len(sizes)))),
            "overlapping": int(np.count_nonzero(overlapping)), "inside": bool((uv >= 0).all() and (uv <= 1).all())}


def _largest(path):
    objects = pipeline.import_mesh_file(path)
    obj = max(objects, key=lambda o: len(o.data.polygons))
    select_only(obj)
    return obj


def _assert_maps_clean(obj, kind):
    """Auto or an Atlas preset through the operator: no flipped, collapsed or overlapping face by the
    independent check, and an atlas inside the unit square."""
    options = {"mapping": "AUTO"} if kind == "AUTO" else {"mapping": "ATLAS", "unwrap_preset": kind}
    assert bpy.ops.textury.map_uv(uv_layer="Checked", **options) == {"FINISHED"}
    found = independent_problems(obj.data, "Checked")
    assert (found["flipped"], found["collapsed"], found["overlapping"]) == (0, 0, 0), found
    if kind != "AUTO":
        assert found["inside"]


@pytest.mark.parametrize("name", MESHES)
@pytest.mark.parametrize("kind", ["AUTO", "FAST", "BALANCED"])
def test_every_layout_of_every_real_mesh_is_clean(scene, name, kind):
    obj = _largest(CORPUS / name)
    _assert_maps_clean(obj, kind)


# Meshes like the corpus's: its meshes with their nearly flat faces dissolved into n-gons, concave and
# slightly bent (what a CAD export or a decimation leaves), and smoothed once (creases folded shut, faces
# turned into bow ties where a sharp part is thin).
VARIANTS = [(name, "DISSOLVE") for name in MESHES] + [(name, "SUBDIVIDE") for name in
                                                       ("adis16480.obj", "fandisk.obj", "helmet.glb", "milktruck.glb",
                                                        "spot.obj", "teapot.obj")]


def _variant(name, kind):
    obj = _largest(CORPUS / name)
    if kind == "DISSOLVE":
        modifier = obj.modifiers.new("Dissolve", "DECIMATE")
        modifier.decimate_type, modifier.angle_limit = "DISSOLVE", 0.09  # radians, about 5 degrees
    else:
        modifier = obj.modifiers.new("Smooth", "SUBSURF")
        modifier.levels = 1
    bpy.ops.object.modifier_apply(modifier=modifier.name)
    return obj


@pytest.mark.parametrize(("name", "variant"), VARIANTS)
@pytest.mark.parametrize("kind", ["AUTO", "FAST"])
def test_every_layout_of_meshes_like_the_corpus_is_clean(scene, name, variant, kind):
    obj = _variant(name, variant)
    if variant == "DISSOLVE":
        assert max(len(polygon.vertices) for polygon in obj.data.polygons) > 8  # n-gons, as meant
    _assert_maps_clean(obj, kind)


def _share_of_square(mesh, layer: str) -> float:
    """The share of its layout's bounding square a UV map covers: the sum of its fan triangles' areas
    (shoelace, over the slow API) over the square's area. Faces lying over others count twice, which only
    flatters a layout that overlaps."""
    arrays = slow_arrays(mesh)
    uv = uv_of(mesh, layer).astype(np.float64)
    sizes = np.diff(np.r_[arrays.face_start, len(arrays.corner_vert)])
    start = np.repeat(arrays.face_start, sizes - 2)
    step = np.arange(len(start)) - np.repeat(np.cumsum(sizes - 2) - (sizes - 2), sizes - 2)
    a, b, c = uv[start], uv[start + step + 1], uv[start + step + 2]
    area = 0.5 * np.abs((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))
    return float(area.sum() / np.ptp(uv, axis=0).max() ** 2)


@pytest.mark.parametrize("name", MESHES)
def test_the_fast_atlas_covers_at_least_smart_uv_projects_share_of_the_square(scene, name):
    # Smart UV Project as it comes (no margin, which a baked texture bleeds across) against the Fast atlas
    # with its padding, on the same object, each share measured the same independent way.
    obj = _largest(CORPUS / name)
    assert bpy.ops.textury.map_uv(mapping="ATLAS", unwrap_preset="FAST", uv_layer="Fast") == {"FINISHED"}
    obj.data.uv_layers.new(name="Smart")
    obj.data.uv_layers.active = obj.data.uv_layers["Smart"]
    bpy.ops.object.mode_set(mode="EDIT")
    bpy.ops.mesh.select_all(action="SELECT")
    assert bpy.ops.uv.smart_project() == {"FINISHED"}
    bpy.ops.object.mode_set(mode="OBJECT")
    fast, smart = _share_of_square(obj.data, "Fast"), _share_of_square(obj.data, "Smart")
    assert fast >= smart, (fast, smart)


def _scaled_layouts(name, scales):
    layouts = {}
    for scale in scales:
        bpy.ops.wm.read_factory_settings(use_empty=True)
        obj = _largest(CORPUS / name)
        obj.data.transform(np.diag([scale, scale, scale, 1.0]).tolist())
        for preset in ("FAST", "BALANCED"):
            assert bpy.ops.textury.map_uv(mapping="ATLAS", unwrap_preset=preset, uv_layer=preset) == {"FINISHED"}
            found = independent_problems(obj.data, preset)
            assert (found["flipped"], found["collapsed"], found["overlapping"]) == (0, 0, 0), (scale, preset, found)
            layouts[scale, preset] = uv_of(obj.data, preset).copy()
    return layouts


@pytest.mark.parametrize("name", ["fandisk.obj", "adis16480.obj"])
def test_millimetres_and_kilometres_give_the_same_layout(scene, name):
    # Scales by powers of two change no bit of a single-precision mesh but its size: the layouts must agree.
    layouts = _scaled_layouts(name, (2.0 ** -10, 1.0, 2.0 ** 10))
    for preset in ("FAST", "BALANCED"):
        for scale in (2.0 ** -10, 2.0 ** 10):
            np.testing.assert_allclose(layouts[scale, preset], layouts[1.0, preset], atol=1e-5)
    # A thousandth and a thousand times, rounded to single precision, stay clean (checked in the helper).
    _scaled_layouts(name, (0.001, 1000.0))


@pytest.mark.parametrize(("facing", "planar"), [((0, 0, 1), True), ((0, -1, 0), True), ((1, 0, 0), True),
                                                ((0, 0, -1), False), ((0, 1, 0), False), ((-1, 0, 0), False)])
def test_a_sheet_facing_each_way_gets_a_clean_layout_planar_where_it_reads_right(scene, facing, planar, capsys):
    from mathutils import Vector  # noqa: PLC0415

    bpy.ops.mesh.primitive_grid_add(x_subdivisions=6, y_subdivisions=4, size=2.0)
    obj = bpy.context.active_object
    obj.rotation_mode = "QUATERNION"
    obj.rotation_quaternion = Vector((0, 0, 1)).rotation_difference(Vector(facing))
    bpy.ops.object.transform_apply(rotation=True)
    assert bpy.ops.textury.map_uv(mapping="AUTO", uv_layer="Sheet") == {"FINISHED"}
    found = independent_problems(obj.data, "Sheet")
    assert (found["flipped"], found["collapsed"], found["overlapping"]) == (0, 0, 0)
    assert ("AUTO chose planar" in capsys.readouterr().out) == planar


@pytest.mark.parametrize("budget", [1e-6, 0.05, 20.0])
def test_auto_never_takes_an_overlapping_layout_whatever_its_budget(scene, budget):
    obj = _largest(CORPUS / "teapot.obj")
    assert bpy.ops.textury.map_uv(mapping="AUTO", uv_layer="Budget", time_budget=budget) == {"FINISHED"}
    found = independent_problems(obj.data, "Budget")
    assert (found["flipped"], found["collapsed"], found["overlapping"]) == (0, 0, 0)


# Two objects sharing one mesh, with an emissive material, exported as an engine would get them (in a
# process of its own: Blender 4.2's glTF exporter leaves the process to crash when it exits).
_TWINS = """
import sys, bpy
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.mesh.primitive_uv_sphere_add(radius=0.5)
first = bpy.context.active_object
second = bpy.data.objects.new("Twin", first.data)
second.location = (2.0, 0.0, 0.0)
bpy.context.scene.collection.objects.link(second)
material = bpy.data.materials.new("Glow")
if material.node_tree is None:
    material.use_nodes = True
bsdf = next(node for node in material.node_tree.nodes if node.type == "BSDF_PRINCIPLED")
bsdf.inputs["Emission Strength"].default_value = 1.0
bsdf.inputs["Emission Color" if "Emission Color" in bsdf.inputs else "Emission"].default_value = (1, 1, 1, 1)
first.data.materials.append(material)
bpy.ops.export_scene.gltf(filepath=sys.argv[1], export_format="GLB")
"""


def test_instanced_and_emissive_gltf_meshes_are_mapped_and_show_the_new_texture(scene, tmp_path):
    path = tmp_path / "twins.glb"
    subprocess.run([sys.executable, "-c", _TWINS, str(path)], capture_output=True, timeout=300, check=False)
    assert path.is_file()
    objects = pipeline.import_mesh_file(path)
    assert len(objects) == 2 and all(obj.data.users == 1 for obj in objects)
    from addon.blender import materials, uvmap  # noqa: PLC0415
    from addon.core.uv import mapping  # noqa: PLC0415

    uvmap.map_objects(objects, mapping.MappingOptions(mapping="SPHERICAL"), "Textury")
    image = bpy.data.images.new("grid", 8, 8)
    for obj in objects:
        materials.show_image(obj, image, "Textury", "REPEAT", every_material=True)
        assert obj.active_material.name.startswith("Glow")  # the file's own material, not a new one
        bsdf = materials.principled(obj.active_material)
        emission = next(name for name in materials.EMISSION_SOCKETS if name in bsdf.inputs)
        links = obj.active_material.node_tree.links
        shown = {link.to_socket.name for link in links if link.from_node.name == materials.IMAGE_NODE}
        glowing = {link.to_socket.name for link in links if link.from_node.name == materials.EMISSION_NODE}
        assert "Base Color" in shown and emission in glowing


def _glowing_plane(glow_map: bool):
    """A plane whose material glows at strength 1: white all over, or (``glow_map``) through an emission
    map black on the left half of the UV square and white on the right, as an engine's glTF material."""
    bpy.ops.mesh.primitive_plane_add(size=2.0)
    obj = bpy.context.active_object
    material = bpy.data.materials.new("Glow")
    if material.node_tree is None:
        material.use_nodes = True
    tree = material.node_tree
    bsdf = next(node for node in tree.nodes if node.type == "BSDF_PRINCIPLED")
    bsdf.inputs["Emission Strength"].default_value = 1.0
    socket = bsdf.inputs["Emission Color" if "Emission Color" in bsdf.inputs else "Emission"]
    if glow_map:
        image = bpy.data.images.new("glow map", 8, 8, float_buffer=True)
        pixels = np.ones((8, 8, 4), dtype=np.float32)
        pixels[:, :4, :3] = 0.0
        image.pixels.foreach_set(pixels.reshape(-1))
        node = tree.nodes.new("ShaderNodeTexImage")
        node.image, node.interpolation = image, "Closest"
        tree.links.new(node.outputs["Color"], socket)
    else:
        socket.default_value = (1.0, 1.0, 1.0, 1.0)
    obj.data.materials.append(material)
    return obj, tree


@pytest.mark.parametrize("glow_map", [False, True])
def test_an_emissive_material_glows_with_the_new_texture_where_it_glowed_and_nowhere_else(scene, glow_map):
    # Cycles' EMIT bake of the material once the preview's texture is wired in: a white glow shows the
    # texture; an emission map keeps its black half black and shows the texture on its white half.
    from addon.blender import materials  # noqa: PLC0415

    obj, tree = _glowing_plane(glow_map)
    colour = (0.2, 0.5, 0.8)
    texture = bpy.data.images.new("new texture", 4, 4, float_buffer=True)
    texture.pixels.foreach_set(np.tile([*colour, 1.0], 16).astype(np.float32))
    materials.show_image(obj, texture, obj.data.uv_layers.active.name, "REPEAT", every_material=True)
    materials.show_image(obj, texture, obj.data.uv_layers.active.name, "REPEAT", every_material=True)  # reused
    assert sum(node.name.startswith(materials.EMISSION_NODE) for node in tree.nodes) == 1
    scene.render.engine = "CYCLES"
    scene.cycles.device, scene.cycles.samples = "CPU", 1
    size = 16
    target = bpy.data.images.new("emit", size, size, float_buffer=True)
    node = tree.nodes.new("ShaderNodeTexImage")
    node.image = target
    tree.nodes.active = node
    select_only(obj)
    assert bpy.ops.object.bake(type="EMIT", margin=0) == {"FINISHED"}
    pixels = np.empty(size * size * 4, dtype=np.float32)
    target.pixels.foreach_get(pixels)
    emitted = pixels.reshape(size, size, 4)[:, :, :3]
    left, right = emitted[:, : size // 2 - 2], emitted[:, size // 2 + 2:]
    np.testing.assert_allclose(right, np.broadcast_to(colour, right.shape), atol=1e-3)
    np.testing.assert_allclose(left, 0.0 if glow_map else np.broadcast_to(colour, left.shape), atol=1e-3)


_GLOW_EXPORT = """
import json, struct, sys
from pathlib import Path
import bpy
import numpy as np
sys.path.insert(0, sys.argv[1])
from tests.blender.test_real_assets import _glowing_plane
from addon.blender import materials
bpy.ops.wm.read_factory_settings(use_empty=True)
obj, tree = _glowing_plane(glow_map=sys.argv[3] == "map")
texture = bpy.data.images.new("new texture", 4, 4)
texture.filepath_raw, texture.file_format = str(Path(sys.argv[2]).with_name("new texture.png")), "PNG"
texture.save()
materials.show_image(obj, texture, obj.data.uv_layers.active.name, "REPEAT", every_material=True)
bpy.ops.export_scene.gltf(filepath=sys.argv[2], export_format="GLB")
data = open(sys.argv[2], "rb").read()
found = json.loads(data[20:20 + struct.unpack("<I", data[12:16])[0]])
names = [found["images"][texture["source"]]["name"] for texture in found["textures"]]
print("GLTF", json.dumps({"material": found["materials"][0], "textures": names}))
"""


@pytest.mark.parametrize("glow_map", [False, True])
def test_an_exported_emissive_material_keeps_its_own_emission_map(tmp_path, glow_map):
    # Blender's glTF exporter on the wired material: an emission map stays the emissive texture (the new
    # texture is the base colour only); a white glow becomes the new texture at factor 1.
    import json  # noqa: PLC0415

    path = tmp_path / "glow.glb"
    done = subprocess.run([sys.executable, "-c", _GLOW_EXPORT, str(ROOT), str(path), "map" if glow_map else "white"],
                          capture_output=True, text=True, timeout=300, check=False, cwd=ROOT)
    line = next((line for line in done.stdout.splitlines() if line.startswith("GLTF ")), None)
    assert line is not None, done.stdout[-2000:] + done.stderr[-2000:]
    found = json.loads(line[5:])
    material, textures = found["material"], found["textures"]  # each texture's image's name
    base = textures[material["pbrMetallicRoughness"]["baseColorTexture"]["index"]]
    glow = textures[material["emissiveTexture"]["index"]]
    assert base == "new texture" and glow == ("glow map" if glow_map else "new texture"), found
    assert material["emissiveFactor"] == [1, 1, 1]


def test_the_batch_maps_every_file_of_the_corpus(tmp_path):
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "batch.py"), str(CORPUS), "--mapping", "AUTO",
                           "--out", str(tmp_path), "--preview", "0", "--outputs", "MESH"], cwd=ROOT,
                          capture_output=True, text=True,
                          timeout=900)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    assert f"{len(MESHES)} of {len(MESHES)} files mapped" in done.stdout
    for name in MESHES:
        stem = Path(name).stem
        assert (tmp_path / stem / f"{stem}{pipeline.MESH_FORMATS.get(Path(name).suffix.lower(), '.obj')}").is_file()
    assert "Traceback" not in done.stdout + done.stderr


def test_a_bent_ngon_unrolls_exactly_on_blenders_own_triangles(scene):
    # A band bent round 220 degrees of a cylinder, one polygon of 30 corners: Blender triangulates it its
    # own way, and the Fast atlas unrolls it along those triangles, every side kept in proportion.
    angles = np.radians(np.linspace(0.0, 220.0, 15))
    lower = [(float(np.cos(a)), float(np.sin(a)), 0.0) for a in angles]
    upper = [(x, y, 0.4) for x, y, _ in reversed(lower)]
    mesh = bpy.data.meshes.new("Band")
    mesh.from_pydata(lower + upper, [], [list(range(30))])
    obj = bpy.data.objects.new("Band", mesh)
    bpy.context.scene.collection.objects.link(obj)
    select_only(obj)
    assert bpy.ops.textury.map_uv(mapping="ATLAS", unwrap_preset="FAST", uv_layer="Checked") == {"FINISHED"}
    corners = loop_triangles(mesh)
    arrays = slow_arrays(mesh)
    uv = uv_of(mesh, "Checked").astype(np.float64)[corners]
    xyz = arrays.positions[arrays.corner_vert[corners]]
    ratio = np.stack([np.linalg.norm(uv[:, k] - uv[:, k - 1], axis=1)
                      / np.linalg.norm(xyz[:, k] - xyz[:, k - 1], axis=1) for k in range(3)])
    assert np.ptp(ratio) < 1e-4 * ratio.mean()  # single-precision UVs
    found = independent_problems(mesh, "Checked")
    assert (found["flipped"], found["collapsed"], found["overlapping"], found["inside"]) == (0, 0, 0, True)
