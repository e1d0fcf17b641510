# SPDX-License-Identifier: GPL-3.0-or-later
"""Build the extension zip with Blender's own builder: ``python scripts/build_extension.py``.

Steps: download the xatlas wheels that the manifest lists (into build/wheels, reused next time; never
committed), stage the manifest beside the add-on package in build/extension/textury, build
dist/textury-<version>.zip with ``blender_ext.py build`` (the command-line builder inside the bpy module)
or with ``BLENDER --command extension build`` when ``--blender`` names a Blender binary, then validate the
zip with Blender's own manifest validation.
"""

import argparse
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MANIFEST = ROOT / "blender_manifest.toml"


def read_manifest() -> dict:
    with MANIFEST.open("rb") as handle:
        return tomllib.load(handle)


def wheel_tags(filename: str) -> tuple[str, str, str, str]:
    """``(name, version, python tag, first platform tag)`` of a wheel file name (PEP 427)."""
    parts = Path(filename).stem.split("-")
    name, version, python_tag, _, platform_tag = parts[0], parts[1], parts[2], parts[3], parts[4]
    return name, version, python_tag, platform_tag.split(".")[0]


def fetch_wheels(manifest: dict, cache: Path) -> list[Path]:
    """Download every wheel the manifest lists that the cache lacks; ``returns`` their paths."""
    cache.mkdir(parents=True, exist_ok=True)
    paths = []
    for entry in manifest.get("wheels", []):
        filename = Path(entry).name
        target = cache / filename
        if not target.is_file():
            name, version, python_tag, platform_tag = wheel_tags(filename)
            python_version = f"{python_tag[2]}.{python_tag[3:]}"
            command = [
                sys.executable, "-m", "pip", "download", "--quiet", "--disable-pip-version-check", "--no-deps",
                "--only-binary=:all:", "--platform", platform_tag, "--python-version", python_version,
                "--dest", str(cache), f"{name}=={version}",
            ]
            subprocess.run(command, check=True)
            if not target.is_file():
                raise SystemExit(f"pip did not produce {filename}; check the manifest's wheel names")
        paths.append(target)
    return paths


def stage(manifest: dict, wheels: list[Path], staging: Path) -> Path:
    """Lay out the extension's source folder: the add-on package, the manifest and the wheels."""
    if staging.exists():
        shutil.rmtree(staging)
    shutil.copytree(ROOT / "addon", staging, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    shutil.copy2(MANIFEST, staging / "blender_manifest.toml")
    (staging / "wheels").mkdir()
    for wheel in wheels:
        shutil.copy2(wheel, staging / "wheels" / wheel.name)
    return staging


def builder_command(blender: str | None) -> list[str]:
    """How to call Blender's extension command line: a Blender binary, or blender_ext.py from the bpy wheel."""
    if blender:
        return [blender, "--background", "--factory-startup", "--command", "extension"]
    import importlib.util

    spec = importlib.util.find_spec("bpy")
    if spec is None or not spec.submodule_search_locations:
        raise SystemExit("Neither --blender nor the bpy module is available; run this with the project's .venv")
    package = Path(next(iter(spec.submodule_search_locations)))
    found = sorted(package.glob("*/scripts/addons_core/bl_pkg/cli/blender_ext.py"))
    if not found:
        raise SystemExit(f"blender_ext.py was not found inside {package}")
    return [sys.executable, str(found[-1])]


def build(blender: str | None = None, out: Path = ROOT / "dist") -> Path:
    manifest = read_manifest()
    wheels = fetch_wheels(manifest, ROOT / "build" / "wheels")
    staging = stage(manifest, wheels, ROOT / "build" / "extension" / manifest["id"])
    out.mkdir(parents=True, exist_ok=True)
    command = builder_command(blender)
    zip_path = out / f"{manifest['id']}-{manifest['version']}.zip"
    if zip_path.exists():
        zip_path.unlink()
    subprocess.run([*command, "build", "--source-dir", str(staging), "--output-dir", str(out)], check=True)
    if not zip_path.is_file():
        raise SystemExit(f"The builder did not write {zip_path}")
    subprocess.run([*command, "validate", str(zip_path)], check=True)
    return zip_path


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--blender", help="a Blender binary to build with instead of the bpy module's builder")
    parser.add_argument("--out", type=Path, default=ROOT / "dist", help="output folder (default: dist)")
    args = parser.parse_args(argv)
    try:
        print(build(args.blender, args.out))
    except subprocess.CalledProcessError as error:
        print(f"build failed: {' '.join(error.cmd[:3])} ... exited with {error.returncode}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
