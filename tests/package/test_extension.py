# SPDX-License-Identifier: GPL-3.0-or-later
"""The built extension: build the zip, validate it, install it into an isolated user folder through
Blender's extension API, enable it as bl_ext.test.textury, run an operator, disable and remove it."""

import json
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from scripts import build_extension

HERE = Path(__file__).resolve().parent


@pytest.fixture(scope="module")
def built_zip(tmp_path_factory):
    return build_extension.build(out=tmp_path_factory.mktemp("dist"))


def test_zip_holds_manifest_package_and_every_wheel(built_zip):
    manifest = build_extension.read_manifest()
    assert built_zip.name == f"textury-{manifest['version']}.zip"
    names = set(zipfile.ZipFile(built_zip).namelist())
    assert {"blender_manifest.toml", "__init__.py", "core/uv/mapping.py", "blender/operators.py"} <= names
    for wheel in manifest["wheels"]:
        assert wheel.removeprefix("./") in names
    assert not any("__pycache__" in name for name in names)
    # The wheels cover cp311 (Blender 4.2 to 5.0) and cp313 (5.1 and newer) on each listed platform.
    tags = {build_extension.wheel_tags(Path(w).name)[2] for w in manifest["wheels"]}
    assert tags == {"cp311", "cp313"}


def test_validation_rejects_a_broken_manifest(tmp_path):
    # Blender's validator must be doing real work: a manifest without an id fails.
    broken = tmp_path / "broken.zip"
    text = build_extension.MANIFEST.read_text().replace('id = "textury"', "")
    with zipfile.ZipFile(broken, "w") as archive:
        archive.writestr("blender_manifest.toml", text)
        archive.writestr("__init__.py", "")
    result = subprocess.run(
        [*build_extension.builder_command(None), "validate", str(broken)], capture_output=True, text=True
    )
    assert result.returncode != 0


def test_install_enable_run_disable_remove(built_zip, tmp_path):
    env = dict(os.environ, BLENDER_USER_RESOURCES=str(tmp_path / "user"))
    result = subprocess.run(
        [sys.executable, str(HERE / "install_check.py"), str(built_zip), str(tmp_path / "repo")],
        capture_output=True, text=True, env=env, timeout=300,
    )
    assert result.returncode == 0, result.stderr[-3000:]
    line = next(line for line in result.stdout.splitlines() if line.startswith("RESULT "))
    found = json.loads(line.removeprefix("RESULT "))
    assert found["install"] == ["FINISHED"]
    assert found["enabled"] and found["scene_settings"] and found["xatlas_wheel"]
    assert found["operator"] == ["FINISHED"]
    assert found["uv"] == [[0.0, 0.0], [0.0, 1.0], [1.0, 0.0], [1.0, 1.0]]
    assert found["operator_module"].startswith("bl_ext.test.textury.")
    assert found["xatlas"] == ["FINISHED"]
    assert 0.0 <= found["xatlas_uv_range"][0] < found["xatlas_uv_range"][1] <= 1.0
    assert found["preferences"] == ["//textures", [1024, 1024], 0]
    assert found["presets"] == ["Globe", "Label on a Can", "Marble Statue", "Wooden Crate"]
    assert found["disabled"]
    assert found["uninstall"] == ["FINISHED"] and found["removed"]
