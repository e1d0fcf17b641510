# SPDX-License-Identifier: GPL-3.0-or-later
"""addon.core must import and run in a Python where bpy, bmesh, mathutils and gpu do not exist."""

import pkgutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

BLOCK_BLENDER = """
import importlib.abc, sys
class NoBlender(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.split('.')[0] in ('bpy', 'bmesh', 'mathutils', 'gpu', 'bpy_extras'):
            raise ImportError('blocked: ' + name)
        return None
sys.meta_path.insert(0, NoBlender())
import importlib
for name in sys.argv[1:]:
    importlib.import_module(name)
blender = [m for m in sys.modules if m.split('.')[0] in ('bpy', 'bmesh', 'mathutils', 'gpu')]
assert not blender, blender
print('imported', len(sys.argv) - 1)
"""


def core_modules():
    """Every module of addon.core, its subpackages included, and of addon.batch (the batch's side that runs
    before any Blender)."""
    import addon.batch  # noqa: PLC0415
    import addon.core  # noqa: PLC0415

    return sorted([info.name for info in pkgutil.walk_packages(addon.core.__path__, "addon.core.")]
                  + [info.name for info in pkgutil.walk_packages(addon.batch.__path__, "addon.batch.")])


def test_core_has_the_expected_modules():
    found = core_modules()
    assert {"addon.core.meshdata", "addon.core.uv.mapping", "addon.core.texture.bake", "addon.core.io.images",
            "addon.core.io.xatlas_adapter", "addon.batch.runner"} <= set(found)


def test_every_core_module_imports_without_blender():
    modules = ["addon", "addon.core", "addon.batch", *core_modules(), "scripts.batch"]
    result = subprocess.run(
        [sys.executable, "-c", BLOCK_BLENDER, *modules], cwd=ROOT, capture_output=True, text=True, check=False
    )
    assert result.returncode == 0, result.stderr
    assert f"imported {len(modules)}" in result.stdout


def test_blocking_really_blocks_bpy():
    # The guard above would prove nothing if it let bpy through.
    result = subprocess.run(
        [sys.executable, "-c", BLOCK_BLENDER, "addon.blender.registration"],
        cwd=ROOT, capture_output=True, text=True, check=False,
    )
    assert result.returncode != 0 and "blocked: bpy" in result.stderr
