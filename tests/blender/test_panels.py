# SPDX-License-Identifier: GPL-3.0-or-later
"""The artist's side, headless: every panel and menu drawn against the real context through a layout that
records what it draws, presets, poll messages and tooltips."""

from types import SimpleNamespace

import bpy
import pytest

from addon.blender import operators, panels, properties, registration
from addon.core.texture import procedural
from tests.blender.helpers import load_sample, select_only


class OperatorButton:
    """What ``layout.operator`` returns: records the properties the panel sets on the button."""

    def __init__(self, idname):
        object.__setattr__(self, "idname", idname)
        object.__setattr__(self, "values", {})

    def __setattr__(self, name, value):
        self.values[name] = value


class Layout:
    """Records every call a ``draw()`` makes; nested layouts share the record."""

    def __init__(self, record=None):
        self.__dict__["record"] = record if record is not None else []

    def __setattr__(self, name, value):  # use_property_split and friends
        self.record.append(("set", name, value))

    def prop(self, data, name, **kwargs):
        self.record.append(("prop", data, name))

    def prop_search(self, data, name, search_data, search_name, **kwargs):
        self.record.append(("prop", data, name))
        self.record.append(("search", search_data, search_name))

    def operator(self, idname, **kwargs):
        button = OperatorButton(idname)
        self.record.append(("operator", button))
        return button

    def menu(self, idname, **kwargs):
        self.record.append(("menu", idname))

    def label(self, text="", **kwargs):
        self.record.append(("label", text))

    def template_icon(self, icon_value=0, **kwargs):
        self.record.append(("icon", icon_value))

    def separator(self, **kwargs):
        pass

    def column(self, **kwargs):
        return Layout(self.record)

    row = box = column


def _draw(cls, method="draw"):
    layout = Layout()
    attributes = {key: getattr(cls, key) for key in ("preset_operator", "preset_add_operator") if hasattr(cls, key)}
    attributes["bl_idname"] = getattr(cls, "bl_idname", cls.__name__)
    getattr(cls, method)(SimpleNamespace(layout=layout, **attributes,
                                         path_menu=lambda *args, **kwargs: layout.record.append(("paths", args))),
                         bpy.context)
    return layout.record


def _props(record):
    return [(data, name) for kind, *rest in record if kind == "prop" for data, name in [rest]]


def _buttons(record):
    return [rest[0] for kind, *rest in record if kind == "operator"]


def _check_record(record):
    """Every property drawn exists on its data; every button is a registered operator that accepts every
    property the panel hands it (type-checked by Blender on a real set of operator properties)."""
    for data, name in _props(record):
        assert name in data.bl_rna.properties, name
    for kind, *rest in record:
        if kind == "search":
            assert hasattr(rest[0], rest[1])
        if kind == "menu":
            assert hasattr(bpy.types, rest[0]), rest[0]
    for button in _buttons(record):
        category, name = button.idname.split(".")
        operator = getattr(getattr(bpy.ops, category), name)
        assert operator.poll is not None
        accepted = operator.get_rna_type().properties
        real = bpy.context.window_manager.operator_properties_last(button.idname)
        for key, value in button.values.items():
            assert key in accepted, (button.idname, key)
            setattr(real, key, value)  # raises if Blender refuses the value
    return record


PANELS = [cls for cls in panels.classes if issubclass(cls, bpy.types.Panel)]


def test_the_sidebar_has_the_panels_in_the_order_of_the_work():
    top = [cls for cls in PANELS if not getattr(cls, "bl_parent_id", "")]
    assert [(cls.bl_label, cls.bl_category, cls.bl_space_type, cls.bl_region_type) for cls in top] == [
        (label, "Textury", "VIEW_3D", "UI") for label in ("Mapping", "Analyse", "Solid Textures", "Environment",
                                                          "Hypertexture", "Output")]
    assert [cls.bl_order for cls in top] == sorted(cls.bl_order for cls in top)
    assert all(issubclass(cls, panels.TexturyPanel) for cls in PANELS)
    # Height images to normal maps: a closed sub-panel of Solid Textures.
    assert panels.TEXTURY_PT_bump.bl_parent_id == "TEXTURY_PT_solid"
    assert PANELS.index(panels.TEXTURY_PT_bump) > PANELS.index(panels.TEXTURY_PT_solid)


def test_the_normal_maps_options_show_when_normal_is_ticked(scene):
    select_only(load_sample("can"))
    settings = bpy.context.scene.textury
    normal_options = {"bump_distance", "normal_space", "normal_green"}
    for channels in ({"COLOR"}, {"COLOR", "NORMAL"}):
        settings.channels = channels
        record = _check_record(_draw(panels.TEXTURY_PT_solid))
        drawn = {name for _, name in _props(record)}
        assert (normal_options <= drawn) == ("NORMAL" in channels)
        assert not normal_options & drawn or "NORMAL" in channels
        (button,) = _buttons(record)
        assert {key: button.values[key] for key in normal_options} == {key: getattr(settings, key)
                                                                       for key in normal_options}
    settings.height_image, settings.bump_distance = "//bricks_height.png", 0.25
    record = _check_record(_draw(panels.TEXTURY_PT_bump))
    assert {"height_image", "uv_layer", "resolution", "margin", *normal_options} <= {n for _, n in _props(record)}
    (button,) = _buttons(record)
    assert button.idname == "textury.bake_bump"
    assert button.values["height_image"] == "//bricks_height.png" and button.values["bump_distance"] == 0.25


def test_the_menus_offer_exactly_what_the_core_maps():
    from addon.core.uv import mapping  # noqa: PLC0415

    assert [item[0] for item in properties.MAPPING_ITEMS] == [*mapping.MAPPINGS, "AUTO"]
    assert [item[0] for item in properties.PRESET_ITEMS] == list(mapping.ATLAS_PRESETS)


@pytest.mark.parametrize("kind", [item[0] for item in properties.MAPPING_ITEMS])
def test_the_mapping_panel_shows_what_applies_and_passes_it_on(scene, kind):
    select_only(load_sample("can"))
    settings = bpy.context.scene.textury
    settings.mapping = kind
    record = _check_record(_draw(panels.TEXTURY_PT_mapping))
    drawn = {name for _, name in _props(record)}
    assert ("caps" in drawn) == (kind == "CYLINDRICAL")
    assert ("cube_atlas" in drawn) == (kind == "CUBE")
    assert ("mirror_u" in drawn) == (kind in ("CYLINDRICAL", "SPHERICAL"))
    assert ("unwrap_preset" in drawn) == (kind in ("ATLAS", "AUTO"))
    assert ("time_budget" in drawn) == (kind == "AUTO")
    (mapping_button, coordinates_button) = _buttons(record)
    assert mapping_button.idname == "textury.map_uv" and mapping_button.values["mapping"] == kind
    assert set(mapping_button.values) == set(properties.MAPPING_KEYS)
    assert coordinates_button.idname == "textury.solid_coords"
    assert ("menu", "TEXTURY_MT_presets") in _check_record(_draw(panels.TEXTURY_PT_mapping, "draw_header_preset"))


@pytest.mark.parametrize("texture", list(procedural.TEXTURES))
def test_the_solid_texture_panel_draws_each_texture_s_own_parameters(scene, texture):
    select_only(load_sample("can"))
    settings = bpy.context.scene.textury
    settings.texture = texture
    record = _check_record(_draw(panels.TEXTURY_PT_solid))
    group = getattr(settings.params, texture.lower())
    drawn = [name for data, name in _props(record) if data == group]
    assert drawn == [param.name for param in procedural.TEXTURES[texture].params]
    assert "output_folder" not in {name for _, name in _props(record)}  # the Output panel has it
    (button,) = _buttons(record)
    assert button.idname == "textury.bake_solid" and button.values["params_from_scene"] is True


def test_output_analyse_and_menus_draw(scene):
    obj = load_sample("globe")
    select_only(obj)
    output = _check_record(_draw(panels.TEXTURY_PT_output))
    assert {name for _, name in _props(output)} == {"output_folder", "image_format"}
    analyse = _check_record(_draw(panels.TEXTURY_PT_analyse))
    assert [button.idname for button in _buttons(analyse)] == ["textury.analyze"]
    assert not [rest for kind, *rest in analyse if kind == "label"]  # nothing analysed yet
    assert bpy.ops.textury.analyze(candidates=False) == {"FINISHED"}
    labels = [text for kind, *text in _draw(panels.TEXTURY_PT_analyse) if kind == "label"]
    assert labels and labels[0][0].startswith("Surface:")
    menu = _check_record(_draw(panels.TEXTURY_MT_object))
    assert {button.idname for button in _buttons(menu)} == {
        "textury.map_uv", "textury.analyze", "textury.solid_coords", "textury.bake_solid", "textury.bake_bump",
        "textury.bake_material", "textury.build_cubemap", "textury.bake_hypertexture"}
    for _, draw in panels.MENUS:
        record = Layout()
        draw(SimpleNamespace(layout=record), bpy.context)
        _check_record(record.record)


def test_the_last_bake_is_previewed_in_the_output_panel(scene, tmp_path):
    obj = load_sample("crate")
    select_only(obj)
    assert bpy.ops.textury.bake_solid(texture="WOOD", resolution=(32, 32), output_folder=str(tmp_path)) == {"FINISHED"}
    settings = bpy.context.scene.textury
    assert settings.last_image in bpy.data.images
    labels = [text for kind, *text in _draw(panels.TEXTURY_PT_output) if kind == "label"]
    assert labels and labels[0][0].startswith(f"Last bake: {settings.last_image} (32 x 32)")


def _bundled(name):
    return str(panels.BUNDLED_PRESETS / f"{name}.py")


@pytest.mark.parametrize(("preset", "expected"), [
    ("Label on a Can", {"mapping": "CYLINDRICAL", "mirror_u": True, "caps": True}),
    ("Globe", {"mapping": "SPHERICAL", "mirror_u": True}),
    ("Marble Statue", {"mapping": "AUTO", "texture": "MARBLE", "supersample": 2, "image_format": "PNG16"}),
    ("Wooden Crate", {"mapping": "CUBE", "texture": "WOOD", "image_format": "PNG8"}),
])
def test_presets_set_the_settings_the_buttons_pass_to_the_operators(scene, preset, expected):
    select_only(load_sample("can"))
    assert bpy.ops.script.execute_preset(filepath=_bundled(preset), menu_idname="TEXTURY_MT_presets") == {"FINISHED"}
    settings = bpy.context.scene.textury
    for key, value in expected.items():
        assert getattr(settings, key) == value, key
    buttons = _buttons(_draw(panels.TEXTURY_PT_mapping)) + _buttons(_draw(panels.TEXTURY_PT_solid))
    passed = {**buttons[0].values, **buttons[2].values}
    for key, value in expected.items():
        assert passed[key] == value, key
    # The preset menu lists the bundled presets and the user's folder.
    (paths,) = [rest[0] for kind, *rest in _draw(panels.TEXTURY_MT_presets) if kind == "paths"]
    assert str(panels.BUNDLED_PRESETS) in paths[0]


def test_adding_a_preset_keeps_the_current_settings(scene, tmp_path, monkeypatch):
    monkeypatch.setattr(bpy.utils, "user_resource", lambda *args, **kwargs: str(tmp_path))
    settings = bpy.context.scene.textury
    settings.mapping, settings.tiles_u = "SPHERICAL", 3.0
    assert bpy.ops.textury.preset_add(name="Three Times") == {"FINISHED"}
    (written,) = tmp_path.glob("*.py")
    assert written.stem.lower() == "three_times"
    settings.mapping, settings.tiles_u = "PLANAR", 1.0
    assert bpy.ops.script.execute_preset(filepath=str(written), menu_idname="TEXTURY_MT_presets") == {"FINISHED"}
    assert settings.mapping == "SPHERICAL" and settings.tiles_u == 3.0


class PollRecorder:
    message = None

    @classmethod
    def poll_message_set(cls, message):
        cls.message = message


def _context(mode="OBJECT", selected=(), active=None):
    return SimpleNamespace(mode=mode, selected_objects=list(selected), objects_in_mode_unique_data=list(selected),
                           active_object=active, object=active)


def test_the_environment_panel_passes_its_settings_and_works_without_a_mesh(scene):
    settings = bpy.context.scene.textury
    settings.env_resolution, settings.env_layout, settings.env_center = 64, "STRIP", "CURSOR"
    record = _check_record(_draw(panels.TEXTURY_PT_environment))
    drawn = {name for _, name in _props(record)}
    assert {"env_center", "env_resolution", "env_layout", "env_equirect_width", "env_image_format",
            "env_set_world", "env_set_material"} <= drawn
    assert "env_hide_active" not in drawn  # only with the active object as the centre
    (button,) = _buttons(record)
    assert button.idname == "textury.build_cubemap"
    assert (button.values["resolution"], button.values["layout"], button.values["center"]) == (64, "STRIP", "CURSOR")
    assert button.values["output_folder"] == settings.output_folder
    labels = [text for kind, *text in record if kind == "label"]
    assert labels[0][0] == "No cube map built yet"
    empty = SimpleNamespace(type="EMPTY", name="Empty")
    cls = operators.TEXTURY_OT_build_cubemap
    assert cls.poll.__func__(PollRecorder, _context("OBJECT", [empty], empty)) is True  # any scene has a centre
    PollRecorder.message = None
    assert cls.poll.__func__(PollRecorder, _context("EDIT_MESH", [], None)) is False
    assert "Object Mode" in PollRecorder.message


@pytest.mark.parametrize("hypertexture", ["FUR", "FIRE"])
def test_the_hypertexture_panel_draws_each_ones_parameters_or_says_why_it_cannot(scene, hypertexture):
    from addon.blender import volumes  # noqa: PLC0415
    from addon.core.texture import hypertexture as hyper  # noqa: PLC0415

    select_only(load_sample("globe"))
    settings = bpy.context.scene.textury
    settings.hypertexture = hypertexture
    record = _check_record(_draw(panels.TEXTURY_PT_hypertexture))
    if volumes.available() is not None:
        assert [text for kind, *text in record if kind == "label"] == [[volumes.available()]]
        return
    group = getattr(settings.hyper_params, hypertexture.lower())
    assert [name for data, name in _props(record) if data == group] == [
        param.name for param in hyper.HYPERTEXTURES[hypertexture].params]
    (button,) = _buttons(record)
    assert button.idname == "textury.bake_hypertexture" and button.values["params_from_scene"] is True
    assert button.values["hypertexture"] == hypertexture


@pytest.mark.parametrize("cls", [cls for cls in operators.classes
                                 if cls.bl_idname not in ("textury.preset_add", "textury.build_cubemap")])
def test_operators_refuse_contexts_they_cannot_work_in_and_say_why(scene, cls):
    mesh = load_sample("crate")
    empty = SimpleNamespace(type="EMPTY", name="Empty")
    for context, wanted in ((_context("SCULPT", [mesh], mesh), "Mode"),
                            (_context("OBJECT", [empty], empty), "mesh")):
        PollRecorder.message = None
        assert cls.poll.__func__(PollRecorder, context) is False
        assert PollRecorder.message and wanted.lower() in PollRecorder.message.lower()
    from addon.blender import volumes  # noqa: PLC0415

    if cls.bl_idname == "textury.bake_hypertexture" and volumes.available() is not None:
        PollRecorder.message = None  # where Blender has no OpenVDB, never available, and it says why
        assert cls.poll.__func__(PollRecorder, _context("OBJECT", [mesh], mesh)) is False
        assert "OpenVDB" in PollRecorder.message
    else:
        assert cls.poll.__func__(PollRecorder, _context("OBJECT", [mesh], mesh)) is True
    if cls.bl_idname in ("textury.bake_solid", "textury.bake_bump", "textury.bake_material"):
        PollRecorder.message = None
        assert cls.poll.__func__(PollRecorder, _context("EDIT_MESH", [mesh], mesh)) is False
        assert "Object Mode" in PollRecorder.message


def _our_structs():
    for cls in registration.CLASSES:
        if issubclass(cls, (bpy.types.Operator, bpy.types.PropertyGroup, bpy.types.AddonPreferences)):
            yield cls


def test_every_property_and_operator_has_a_tooltip():
    for cls in _our_structs():
        rna = cls.bl_rna
        if issubclass(cls, bpy.types.Operator):
            category, name = cls.bl_idname.split(".")
            rna = getattr(getattr(bpy.ops, category), name).get_rna_type()
            assert rna.description.strip(), cls.__name__
        for prop in rna.properties:
            if prop.identifier in ("rna_type", "name", "bl_idname") or prop.is_hidden:
                continue
            assert prop.description.strip(), f"{cls.__name__}.{prop.identifier}"
