# SPDX-License-Identifier: GPL-3.0-or-later
"""Register, unregister and register again: nothing of ours is left behind, and it all works again."""

import bpy
import pytest

import addon
from addon.blender import panels, registration


def _ours_in_types():
    return sorted(name for name in dir(bpy.types)
                  if name.startswith("TEXTURY_") or name in ("TexturySettings", "TexturyPreferences"))


def _menu_functions():
    found = []
    for menu, _ in panels.MENUS:
        found += [f for f in getattr(menu.draw, "_draw_funcs", []) if f.__module__.startswith("addon.")]
    return found


def _handler_count():
    lists = (getattr(bpy.app.handlers, name) for name in dir(bpy.app.handlers) if not name.startswith("_"))
    return sum(len(handlers) for handlers in lists if isinstance(handlers, list))


def _keymap_items():
    keyconfig = bpy.context.window_manager.keyconfigs.addon
    return 0 if keyconfig is None else sum(len(km.keymap_items) for km in keyconfig.keymaps)


def test_register_unregister_register_leaves_nothing(scene):
    # The session fixture registered the add-on; everything of ours is present now.
    assert all(cls.is_registered for cls in registration.CLASSES)
    assert _ours_in_types()
    assert hasattr(bpy.types.Scene, "textury")
    assert len(_menu_functions()) == len(panels.MENUS)
    handlers, keymaps = _handler_count(), _keymap_items()

    addon.unregister()
    try:
        assert not any(cls.is_registered for cls in registration.CLASSES)
        assert _ours_in_types() == []
        assert not hasattr(bpy.types.Scene, "textury")
        assert _menu_functions() == []
        with pytest.raises(AttributeError, match="could not be found"):
            bpy.ops.textury.map_uv()
        assert _handler_count() <= handlers
        assert _keymap_items() <= keymaps
    finally:
        addon.register()
    assert len(_menu_functions()) == len(panels.MENUS)
    bpy.ops.mesh.primitive_plane_add()
    assert bpy.ops.textury.map_uv(mapping="PLANAR", uv_layer="Again") == {"FINISHED"}
    assert "Again" in bpy.context.active_object.data.uv_layers
    assert bpy.context.scene.textury.mapping == "CYLINDRICAL"


def test_every_operator_is_registered_under_our_prefix():
    for cls in registration.CLASSES:
        idname = getattr(cls, "bl_idname", None)
        if idname and issubclass(cls, bpy.types.Operator):
            assert idname.startswith("textury.")
            category, name = idname.split(".")
            assert getattr(getattr(bpy.ops, category), name).poll is not None
            if "INTERNAL" not in cls.bl_options:  # the preset operator writes a file, not Blender data
                assert "UNDO" in cls.bl_options
