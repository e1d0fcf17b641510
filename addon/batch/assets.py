# SPDX-License-Identifier: GPL-3.0-or-later
"""A job's inputs: the mesh files named or found in folders (recursively), each with its path below its
input folder (what job-file overrides match) and a safe, unique id (its folder's name under OUT)."""

import fnmatch
from dataclasses import dataclass
from pathlib import Path

from ..core.io import files

MESH_SUFFIXES = (".obj", ".glb", ".gltf", ".fbx", ".ply", ".stl", ".blend")


@dataclass(frozen=True)
class Asset:
    """One input file: ``path``, ``relative`` (POSIX path below the folder it was found in; the file name
    for a file named directly) and ``id``."""

    path: Path
    relative: str
    id: str = ""


def collect(inputs, only: str | None = None) -> list[Asset]:
    """The mesh files of ``inputs`` (files, or folders searched recursively, hidden entries skipped), in a
    stable order, with ``only`` (a glob on the file name, or on the relative path when it holds '/')
    applied; each given its id (:func:`assign_ids`)."""
    found = []
    for item in map(Path, inputs):
        if item.is_dir():
            for path in sorted(item.rglob("*")):
                relative = path.relative_to(item)
                if (path.suffix.lower() in MESH_SUFFIXES and path.is_file()
                        and not any(part.startswith(".") for part in relative.parts)):
                    found.append(Asset(path, relative.as_posix()))
        else:
            found.append(Asset(item, item.name))
    if only:
        found = [asset for asset in found if fnmatch.fnmatchcase(
            asset.relative if "/" in only else asset.relative.rsplit("/", 1)[-1], only)]
    return assign_ids(found)


def assign_ids(assets) -> list[Asset]:
    """Each asset with an id made from its relative path (folders and stem joined by '_', then
    :func:`files.safe_name`): unique without regard to case; where two share one, each gets its format
    too (``crate_fbx``), then a number. The same inputs always get the same ids."""
    def base(asset):
        parts = asset.relative.split("/")
        parts[-1] = Path(parts[-1]).stem
        return files.safe_name("_".join(parts))

    bases = [base(asset) for asset in assets]
    shared = {name.lower() for name in bases if sum(other.lower() == name.lower() for other in bases) > 1}
    taken = set()
    named = []
    for asset, name in zip(assets, bases, strict=True):
        if name.lower() in shared:
            name = files.safe_name(f"{name}_{asset.path.suffix.lstrip('.').lower()}")
        candidate, counter = name, 2
        while candidate.lower() in taken:
            candidate = f"{name}_{counter}"
            counter += 1
        taken.add(candidate.lower())
        named.append(Asset(asset.path, asset.relative, candidate))
    return named
