# SPDX-License-Identifier: GPL-3.0-or-later
"""Job files: TOML (read with the standard library's ``tomllib``) holding an asset's settings as
defaults, the textures to bake and per-glob overrides; every key checked, each mistake named with its line.

::

    mapping = "AUTO"                  # any key of settings.SETTINGS
    [[textures]]                      # zero or more: name, channels, the texture's parameters
    name = "MARBLE"
    channels = ["COLOR", "NORMAL"]
    [[override]]                      # zero or more, applied in order where `match` matches
    match = "props/*.glb"             # a glob on the path below the input folder (no '/': the file name)
    mapping = "CUBE"

An override's ``textures`` replace the list; its other keys replace those values.
"""

import fnmatch
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from ..core.errors import OptionError, TexturyError
from . import settings as settings_module


class JobFileError(TexturyError):
    """A job file that cannot be used; the message names the file, the line and the key."""


@dataclass(frozen=True)
class Override:
    """Settings for the assets whose path matches ``match``."""

    match: str
    values: dict = field(hash=False)
    textures: tuple | None = None

    def matches(self, relative: str) -> bool:
        """Whether the override applies to an asset at ``relative`` (its path below its input folder)."""
        relative = relative.replace("\\", "/")
        target = relative if "/" in self.match else relative.rsplit("/", 1)[-1]
        return fnmatch.fnmatchcase(target.lower(), self.match.lower())


@dataclass(frozen=True)
class Job:
    """A job: its top-level ``values`` and ``textures`` (None: not said) and its ``overrides`` in order."""

    values: dict = field(default_factory=dict, hash=False)
    textures: tuple | None = None
    overrides: tuple = ()
    path: Path | None = None

    def settings_for(self, relative: str, flags=None, flag_textures=None) -> settings_module.AssetSettings:
        """The settings of the asset at ``relative``: defaults, the job, the matching overrides, then
        ``flags`` (checked values from the command line) and ``flag_textures`` (a function of the textures
        so far, from ``--bake`` / ``--channels``); raises :class:`OptionError` for keys that do not fit
        together."""
        layers = [self.values]
        textures = self.textures or ()
        for override in self.overrides:
            if override.matches(relative):
                layers.append(override.values)
                if override.textures is not None:
                    textures = override.textures
        layers.append(flags or {})
        if flag_textures is not None:
            textures = flag_textures(textures)
        return settings_module.resolve(layers, textures)


def load(path) -> Job:
    """Read and check the job file at ``path``: ``returns`` :class:`Job`; raises :class:`JobFileError`."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        reason = getattr(error, "strerror", None) or error
        raise JobFileError(f"Could not read the job file '{path}': {reason}") from None
    return parse(text, path)


def parse(text: str, path=None) -> Job:
    """A job from TOML ``text`` (``path`` only names it in messages)."""
    name = str(path or "job file")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise JobFileError(f"{name}: not valid TOML: {error}") from None
    lines = _KeyLines(text)

    def fail(table, key, message):
        line = lines.find(table, key)
        at = f", line {line}" if line else ""
        raise JobFileError(f"{name}{at}: {message}")

    base = Path(path).resolve().parent if path else None
    values, textures = _table(data, (), fail, allowed_extra=("textures", "override"), base=base)
    overrides = []
    raw_overrides = data.get("override", [])
    if not isinstance(raw_overrides, list):
        fail((), "override", "'override' is a list of tables: write [[override]]")
    for index, table in enumerate(raw_overrides):
        where = ("override", index)
        if not isinstance(table, dict):
            fail((), "override", "each override is a table: write [[override]]")
        match = table.get("match")
        if not isinstance(match, str) or not match:
            fail(where, "match" if "match" in table else None,
                 "each [[override]] needs 'match', a glob such as \"*.fbx\" or \"props/*\"")
        body = {key: value for key, value in table.items() if key != "match"}
        override_values, override_textures = _table(body, where, fail, base=base)
        overrides.append(Override(match, override_values, override_textures))
    return Job(values, textures, tuple(overrides), Path(path) if path else None)


# Keys that name files: relative to the job file's folder.
PATH_KEYS = ("grid",)


def _table(data: dict, where: tuple, fail, allowed_extra=("textures",), base: Path | None = None):
    """The checked setting values and textures (None when absent) of one table of a job file."""
    values = {}
    for key, value in data.items():
        if key in allowed_extra:
            continue
        if key not in settings_module.BY_KEY:
            known = ", ".join(sorted([*settings_module.BY_KEY, *allowed_extra]))
            fail(where, key, f"unknown key '{key}' (the keys are {known})")
        try:
            values[key] = settings_module.BY_KEY[key].check(value)
        except OptionError as error:
            fail(where, key, str(error))
        if key in PATH_KEYS and values[key] and base is not None:
            values[key] = str(base / Path(values[key]).expanduser())
    if "textures" not in data:
        return values, None
    tables = data["textures"]
    if not isinstance(tables, list):
        fail(where, "textures", "'textures' is a list of tables: write [[textures]] (or [[override.textures]])")
    textures = []
    for index, table in enumerate(tables):
        texture_where = (*where, "textures", index)
        try:
            textures.append(settings_module.texture_from(table))
        except OptionError as error:
            bad = _bad_texture_key(table, str(error))
            fail(texture_where, bad, str(error))
    return values, tuple(textures)


def _bad_texture_key(table, message: str):
    """The key of ``table`` that ``message`` speaks of (for its line), else None."""
    if isinstance(table, dict):
        for key in table:
            if f"'{key}'" in message or f"parameter {key}" in message:
                return key
    return None


_HEADER = re.compile(r"^\s*(\[\[?)\s*([A-Za-z0-9_.\-\"' ]+?)\s*\]\]?\s*(#.*)?$")
_KEY = re.compile(r"^\s*[\"']?([A-Za-z0-9_\-]+)[\"']?\s*=")


class _KeyLines:
    """Where each key of a job file is written: line numbers by table (``()`` the top level,
    ``('override', 2)`` the third override, ``('override', 0, 'textures', 1)`` its second texture)."""

    def __init__(self, text: str):
        self.keys = {}
        self.headers = {}
        counts = {}
        current = ()
        for number, line in enumerate(text.splitlines(), start=1):
            header = _HEADER.match(line)
            if header and not _KEY.match(line):
                parts = tuple(part.strip().strip("\"'") for part in header.group(2).split("."))
                if header.group(1) == "[[":
                    parent = self._place(parts[:-1], counts)
                    array = (*parent, parts[-1])
                    index = counts.get(array, -1) + 1
                    counts[array] = index
                    current = (*array, index)
                else:
                    current = self._place(parts, counts)
                self.headers.setdefault(current, number)
                continue
            key = _KEY.match(line)
            if key:
                self.keys.setdefault((current, key.group(1)), number)

    @staticmethod
    def _place(parts, counts) -> tuple:
        """The table path of ``parts`` with each array's latest index (``override.textures`` in the
        third override is ('override', 2, 'textures', ...))."""
        path = ()
        for part in parts:
            path = (*path, part)
            if path in counts:
                path = (*path, counts[path])
        return path

    def find(self, table: tuple, key) -> int | None:
        if key is not None and (table, key) in self.keys:
            return self.keys[(table, key)]
        return self.headers.get(table)
