# SPDX-License-Identifier: GPL-3.0-or-later
"""Preferences (folder, resolution, threads) and the distortion preview after a mapping."""

from pathlib import Path
from types import SimpleNamespace

import bpy
import numpy as np

from addon.blender import preferences
from addon.core.texture import bake
from addon.core.uv import distortion
from tests.blender.helpers import load_sample, loop_triangles, select_only, slow_arrays, uv_of


def test_preferences_fall_back_to_defaults_when_the_add_on_is_not_enabled_through_blender():
    current = preferences.current()
    assert current.output_folder == "//textures" and tuple(current.resolution) == (1024, 1024)
    assert current.threads == 0
    assert preferences.TexturyPreferences.bl_idname == preferences.PACKAGE == "addon"


def test_a_bake_from_a_menu_takes_folder_resolution_and_threads_from_the_preferences(scene, tmp_path, monkeypatch):
    obj = load_sample("crate")
    select_only(obj)
    chosen = SimpleNamespace(output_folder=str(tmp_path / "from prefs"), resolution=(48, 24), threads=1)
    monkeypatch.setattr(preferences, "current", lambda: chosen)
    seen = {}
    original = bake.bake_texture

    def spy(*args, **kwargs):
        seen["threads"] = kwargs.get("threads")
        return original(*args, **kwargs)
    monkeypatch.setattr(bake, "bake_texture", spy)
    assert bpy.ops.textury.bake_solid(texture="CHECKER") == {"FINISHED"}
    (written,) = Path(tmp_path / "from prefs").glob("*.png")
    image = bpy.data.images.load(str(written))
    assert tuple(image.size) == (48, 24) and seen["threads"] == 1
    # Given explicitly (as the panel does), the operator's own values win.
    assert bpy.ops.textury.bake_solid(texture="CHECKER", resolution=(16, 16), output_folder=str(tmp_path / "own")) \
        == {"FINISHED"}
    assert len(list(Path(tmp_path / "own").glob("*.png"))) == 1


def test_auto_can_show_its_distortion_as_face_colours(scene):
    obj = load_sample("can")
    select_only(obj)
    assert bpy.ops.textury.map_uv(mapping="AUTO", uv_layer="Auto", show_distortion=True) == {"FINISHED"}
    attribute = obj.data.attributes["Textury Distortion"]
    colours = np.empty(len(obj.data.polygons) * 4, dtype=np.float32)
    attribute.data.foreach_get("color", colours)
    arrays = slow_arrays(obj.data)
    measured = distortion.measure(arrays.positions, arrays.corner_vert, arrays.face_start, uv_of(obj.data, "Auto"),
                                  triangles=loop_triangles(obj.data))
    np.testing.assert_allclose(colours.reshape(-1, 4), distortion.face_colours(measured), atol=1e-6)
