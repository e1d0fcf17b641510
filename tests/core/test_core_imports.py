# SPDX-License-Identifier: GPL-3.0-or-later
"""addon.core must import and run in a Python where bpy, bmesh, mathutils and gpu do not exist, and each of
its modules says what it offers (``__all__``), which is all that any other module or script takes from it."""

import ast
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


def _core_files() -> dict:
    """Each module of addon.core (subpackages' modules included, their ``__init__`` not): name -> path."""
    found = {}
    for path in sorted((ROOT / "addon" / "core").rglob("*.py")):
        if path.name != "__init__.py":
            found[".".join(path.relative_to(ROOT).with_suffix("").parts)] = path
    return found


def _declared(path) -> tuple[list, set, set]:
    """A module's ``__all__``, its top-level names, and its public functions and classes."""
    tree = ast.parse(path.read_text())
    offered, defined, public = None, set(), set()
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            defined.add(node.name)
            if not node.name.startswith("_"):
                public.add(node.name)
        elif isinstance(node, ast.Assign | ast.AnnAssign):
            for target in node.targets if isinstance(node, ast.Assign) else [node.target]:
                if isinstance(target, ast.Name):
                    defined.add(target.id)
                    if target.id == "__all__":
                        offered = ast.literal_eval(node.value)
    return offered, defined, public


def test_every_core_module_says_what_it_offers():
    for name, path in _core_files().items():
        offered, defined, public = _declared(path)
        assert offered is not None, f"{name} has no __all__"
        assert set(offered) <= defined, f"{name}.__all__ names what it does not define: {set(offered) - defined}"
        assert public <= set(offered), f"{name}: public but not in __all__ (offer it, or give it an underscore): " \
                                       f"{public - set(offered)}"


def _taken_from_core(path, modules) -> list[tuple[str, str]]:
    """Every (core module, name) that a file takes from a core module (other than itself)."""
    tree = ast.parse(path.read_text())
    package = list(path.relative_to(ROOT).with_suffix("").parts[:-1])
    alias, taken = {}, []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            base = ".".join(package[:len(package) - node.level + 1] + [node.module or ""]).strip(".") \
                if node.level else node.module
            for item in node.names:
                if f"{base}.{item.name}" in modules:
                    alias[item.asname or item.name] = f"{base}.{item.name}"
                elif base in modules:
                    taken.append((base, item.name))
        elif isinstance(node, ast.Import):
            alias.update({item.asname: item.name for item in node.names if item.asname and item.name in modules})

    def bound(node) -> set:
        """The names a function (its arguments and what it assigns) or the module itself binds."""
        names = {n.id for n in ast.walk(node) if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Store)}
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.Lambda):
            names |= {a.arg for a in ast.walk(node.args) if isinstance(a, ast.arg)}
        return names

    def visit(node, shadowed):
        """Attributes of a module's alias, where no local name of the same spelling hides the module."""
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.Lambda):
            shadowed = shadowed | bound(node)
        if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) and node.value.id in alias \
                and node.value.id not in shadowed:
            taken.append((alias[node.value.id], node.attr))
        for child in ast.iter_child_nodes(node):
            visit(child, shadowed)

    visit(tree, set())
    return taken


def test_the_core_the_glue_the_batch_and_the_scripts_take_only_what_a_core_module_offers():
    modules = _core_files()
    offered = {name: set(_declared(path)[0] or ()) for name, path in modules.items()}
    folders = ("addon/core", "addon/blender", "addon/batch", "scripts")
    users = [path for folder in folders for path in sorted((ROOT / folder).rglob("*.py"))]
    outside = sorted({(module, name) for path in users for module, name in _taken_from_core(path, modules)
                      if name not in offered[module]})
    assert len(users) > 20 and not outside, outside
