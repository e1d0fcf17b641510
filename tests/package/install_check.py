# SPDX-License-Identifier: GPL-3.0-or-later
"""Run in a fresh Python with BLENDER_USER_RESOURCES pointing at an empty folder:
``python install_check.py ZIP REPO_DIR``. Installs the zip through Blender's extension API, enables it,
runs one operator, disables and removes it, and prints what it found as one JSON line after ``RESULT``."""

import json
import sys
from pathlib import Path

import bpy

# addon_utils is importable only once bpy is.
addon_utils = __import__("addon_utils")

zip_path, repo_dir = sys.argv[1], Path(sys.argv[2])
module = "bl_ext.test.textury"
found = {}

bpy.ops.wm.read_factory_settings(use_empty=True)
repo = bpy.context.preferences.extensions.repos.new(
    name="test", module="test", custom_directory=str(repo_dir), source="USER"
)
found["install"] = sorted(bpy.ops.extensions.package_install_files(
    filepath=zip_path, repo="test", enable_on_install=True))
found["enabled"] = bool(addon_utils.check(module)[1])
found["scene_settings"] = hasattr(bpy.types.Scene, "textury")
found["xatlas_wheel"] = bool(list(Path(bpy.utils.user_resource("EXTENSIONS")).rglob("xatlas*.so")))

bpy.ops.mesh.primitive_plane_add(size=2.0)
found["operator"] = sorted(bpy.ops.textury.map_uv(mapping="PLANAR", uv_layer="Installed"))
mesh = bpy.context.active_object.data
found["uv"] = sorted({tuple(round(c, 6) for c in loop.uv) for loop in mesh.uv_layers["Installed"].data})
found["operator_module"] = bpy.types.TEXTURY_OT_map_uv.__module__
# xatlas runs in a child process from the installed extension's own files and wheels.
bpy.ops.mesh.primitive_monkey_add()
found["xatlas"] = sorted(bpy.ops.textury.map_uv(mapping="ATLAS", uv_layer="Atlas"))
atlas = [value for loop in bpy.context.active_object.data.uv_layers["Atlas"].data for value in loop.uv]
found["xatlas_uv_range"] = [round(min(atlas), 3), round(max(atlas), 3)]
preferences = bpy.context.preferences.addons[module].preferences
found["preferences"] = [preferences.output_folder, list(preferences.resolution), preferences.threads]
panels = sys.modules[module + ".blender.panels"]
found["presets"] = sorted(path.stem for path in panels.BUNDLED_PRESETS.glob("*.py"))

bpy.ops.preferences.addon_disable(module=module)
found["disabled"] = not hasattr(bpy.types.Scene, "textury") and not hasattr(bpy.types, "TEXTURY_OT_map_uv")
index = list(bpy.context.preferences.extensions.repos).index(repo)
found["uninstall"] = sorted(bpy.ops.extensions.package_uninstall(repo_index=index, pkg_id="textury"))
found["removed"] = not (repo_dir / "textury").exists()
print("RESULT", json.dumps(found))
