# SPDX-License-Identifier: GPL-3.0-or-later
"""Every setting of a batch asset, declared once in :data:`SETTINGS`: the job file's keys, the command
line's flags, their checks and their help all come from it.

An asset's settings are the declaration's defaults, then the job file's top level, then each override
whose glob matches the asset, then the command line's flags (see :func:`resolve`). Solid textures to bake
are a list of tables (``[[textures]]``: ``name``, ``channels`` and the texture's own parameters), which
``--bake``, ``--texture-scale`` and ``--channels`` also set.
"""

import hashlib
import json
import math
from dataclasses import dataclass, field

from ..core.errors import OptionError
from ..core.texture import bake, bump, hypertexture, procedural
from ..core.uv import mapping

CHANNELS = ("COLOR", "SPECULAR", "ALPHA", "HEIGHT", "NORMAL")
DEFAULT_CHANNELS = ("COLOR", "SPECULAR")
IMAGE_FORMATS = ("PNG8", "PNG16", "EXR_HALF", "EXR_FLOAT")
# What an asset's folder can hold besides its images and record.json: the mesh in its input's format where
# Blender writes that format (else OBJ), a .glb with the baked maps embedded, a .blend with the materials
# wired (images beside it, relative paths), a preview render, the UV layout drawn.
OUTPUTS = ("MESH", "GLB", "BLEND", "PREVIEW", "LAYOUT")
DEFAULT_OUTPUTS = ("MESH", "GLB", "BLEND", "PREVIEW")


@dataclass(frozen=True)
class Setting:
    """One setting: its job-file ``key`` (the flag is ``--key-with-dashes`` unless ``flag`` says otherwise;
    None: no flag), ``kind`` ('str', 'bool', 'int', 'float', 'choice', 'floats', 'ints', 'choices'),
    ``default``, ``help`` for people, and its limits: ``choices``, ``minimum`` / ``maximum``, ``length``
    (of 'floats' and 'ints'), ``optional`` (None allowed: "not set"). A bool with ``negate`` is turned off
    by its flag (``--no-seam-repair``)."""

    key: str
    kind: str
    default: object
    help: str
    choices: tuple = ()
    minimum: float | None = None
    maximum: float | None = None
    length: int = 0
    optional: bool = False
    flag: str | None = ""
    negate: bool = False

    @property
    def option(self) -> str | None:
        """The command-line flag, or None."""
        if self.flag is None:
            return None
        return self.flag or "--" + self.key.replace("_", "-")

    def check(self, value):
        """``returns`` the value in its type, or raises :class:`OptionError` saying what the key takes."""
        if value is None and self.optional:
            return None
        kind = self.kind
        if kind == "bool":
            if not isinstance(value, bool):
                raise OptionError(f"'{self.key}' takes true or false, not {value!r}")
            return value
        if kind == "str":
            if not isinstance(value, str):
                raise OptionError(f"'{self.key}' takes a string, not {value!r}")
            return value
        if kind == "choice":
            if not isinstance(value, str) or value.upper() not in self.choices:
                raise OptionError(f"'{self.key}' takes one of {', '.join(self.choices)}, not {value!r}")
            return value.upper()
        if kind == "choices":
            if not isinstance(value, (list, tuple)) or not all(isinstance(v, str) for v in value):
                raise OptionError(f"'{self.key}' takes a list of {', '.join(self.choices)}, not {value!r}")
            chosen = {v.upper() for v in value}
            unknown = sorted(chosen - set(self.choices))
            if unknown:
                raise OptionError(f"'{self.key}' takes a list of {', '.join(self.choices)}; "
                                  f"{', '.join(unknown)} is not one")
            return tuple(c for c in self.choices if c in chosen)
        if kind in ("floats", "ints"):
            if not isinstance(value, (list, tuple)) or len(value) != self.length:
                raise OptionError(f"'{self.key}' takes a list of {self.length} numbers, not {value!r}")
            return tuple(self._number(v, "int" if kind == "ints" else "float") for v in value)
        return self._number(value, kind)

    def _number(self, value, kind):
        if isinstance(value, bool) or not isinstance(value, (int, float)) or (kind == "int" and not
                                                                                float(value).is_integer()):
            raise OptionError(f"'{self.key}' takes {'a whole number' if kind == 'int' else 'a number'}, not {value!r}")
        number = int(value) if kind == "int" else float(value)
        if not math.isfinite(number):
            raise OptionError(f"'{self.key}' takes a finite number, not {value!r}")
        if (self.minimum is not None and number < self.minimum) or (self.maximum is not None and number > self.maximum):
            low = "" if self.minimum is None else f"{self.minimum:g}"
            high = "" if self.maximum is None else f"{self.maximum:g}"
            span = f"from {low} to {high}" if low and high else f"at least {low}" if low else f"at most {high}"
            raise OptionError(f"'{self.key}' must be {span}, not {value!r}")
        return number


_MAPPING_NAMES = (*mapping.MAPPINGS, "AUTO", *mapping.OLD_NAMES)

SETTINGS = (
    Setting("uv_layer", "str", "Textury", "the UV map to write (created, or replaced: no other layer changes)"),
    Setting("mapping", "choice", "CYLINDRICAL", "the mapping; AUTO tries every mapping that fits and keeps the best "
            "clean one (XATLAS is the old name of ATLAS)", _MAPPING_NAMES),
    Setting("atlas_preset", "choice", "FAST", "the Atlas mapping's preset: FAST (projection charts), BALANCED or "
            "QUALITY (xatlas)", mapping.ATLAS_PRESETS),
    Setting("ignore_seams", "bool", False, "unfold and xatlas may cross marked seams"),
    Setting("axis", "choice", "Z", "the cylinder's, sphere's or plane's axis", mapping.AXES),
    Setting("origin", "choice", "BOUNDS", "where the cylinder or sphere stands: the bounding box or the object "
            "origin", mapping.ORIGINS),
    Setting("tiles", "floats", (1.0, 1.0), "how often the texture repeats along u and v", minimum=1e-6,
            maximum=1e6, length=2),
    Setting("window", "floats", (0.0, 0.0, 1.0, 1.0), "the UV window of the unit mapping: umin vmin umax vmax",
            minimum=-1e6, maximum=1e6, length=4),
    Setting("mirror_u", "bool", False, "u = angle / 2 pi, readable from outside"),
    Setting("seam_repair", "bool", True, "repair the faces across the cylinder's and sphere's seam",
            flag="--no-seam-repair", negate=True),
    Setting("pole_repair", "bool", True, "repair the sphere's pole corners", flag="--no-pole-repair", negate=True),
    Setting("caps", "bool", True, "map cylinder caps as discs", flag="--no-caps", negate=True),
    Setting("cube_full", "bool", False, "every cube side on the whole UV square"),
    Setting("resolution", "int", 512, "baked image size in texels", minimum=1, maximum=bake.MAX_SIDE),
    Setting("supersampling", "int", 1, "samples per texel along each side", minimum=1, maximum=8),
    Setting("margin", "int", 16, "texels of padding round each island", minimum=0, maximum=1024),
    Setting("format", "choice", "PNG8", "the baked images' format", IMAGE_FORMATS),
    Setting("scale_mode", "choice", "FIT", "FIT: the texture's features across each object's bounding box, so a "
            "millimetre part and a museum scan look alike; OBJECT: per unit of object space", bake.SCALE_MODES),
    Setting("frames", "ints", None, "bake every frame from START to END (the texture's time = frame x "
            "time_per_frame) instead of one still", minimum=0, maximum=1_000_000, length=2, optional=True),
    Setting("time_per_frame", "float", 1.0 / 24.0, "with frames: the texture's time per frame", minimum=0.0,
            maximum=1e6),
    Setting("time", "float", 0.0, "the texture's time for a still", minimum=-1e6, maximum=1e6),
    Setting("bump_distance", "float", None, "with NORMAL: the Bump node's Distance in world units (default: with "
            "scale_mode FIT 2 % of each object's size; with OBJECT 0.1)", minimum=0.0, maximum=1e6,
            optional=True),
    Setting("normal_space", "choice", "TANGENT", "the normal map's space", bump.NORMAL_SPACES),
    Setting("normal_green", "choice", "OPENGL", "OPENGL (Blender, glTF) or DIRECTX (green down; files named "
            "_normal_dx)", bump.GREENS),
    Setting("outputs", "choices", DEFAULT_OUTPUTS, "what each asset's folder gets besides its images and "
            "record.json: " + ", ".join(OUTPUTS), OUTPUTS),
    Setting("preview", "int", 128, "preview render size in pixels, 0 for none", minimum=0, maximum=4096),
    Setting("grid", "str", None, "an image to preview an unbaked mapping with (e.g. samples/uv_grid.png)",
            optional=True),
    Setting("bake_material", "bool", False, "bake each object's own material (its node tree) into maps, one per "
            "Principled BSDF input, and wire a copy of it to them (the first texture is not wired then)"),
    Setting("cubemap", "int", 0, "a cube map of what surrounds each file's largest object, SIZE pixels a face "
            "(Cycles), 0 for none", minimum=0, maximum=8192),
    Setting("hypertexture", "choice", None, "a hypertexture round each object, as OpenVDB (Blender 5.x)",
            tuple(sorted(hypertexture.HYPERTEXTURES)), optional=True),
    Setting("voxel_size", "float", None, "the hypertexture's voxel size in object units (default: the longest "
            "side over 128)", minimum=1e-9, maximum=1e9, optional=True),
)
BY_KEY = {setting.key: setting for setting in SETTINGS}
TEXTURE_KEYS = ("name", "channels")


@dataclass(frozen=True)
class Texture:
    """A solid texture to bake: its ``name``, checked ``params`` (every parameter, defaults filled in) and
    the ``channels`` to write."""

    name: str
    params: dict = field(hash=False)
    channels: tuple = DEFAULT_CHANNELS


def texture_from(table: dict) -> Texture:
    """A ``[[textures]]`` table (``name``, optional ``channels``, the texture's parameters) checked:
    ``returns`` :class:`Texture` or raises :class:`OptionError`."""
    if not isinstance(table, dict):
        raise OptionError(f"a texture is a table with a name, not {table!r}")
    name = table.get("name")
    if not isinstance(name, str) or name.upper() not in procedural.TEXTURES:
        raise OptionError(f"'name' takes one of {', '.join(sorted(procedural.TEXTURES))}, not {name!r}")
    channels = Setting("channels", "choices", DEFAULT_CHANNELS, "", CHANNELS).check(
        table.get("channels", list(DEFAULT_CHANNELS)))
    if not channels:
        raise OptionError(f"'channels' takes at least one of {', '.join(CHANNELS)}")
    params = {key: value for key, value in table.items() if key not in TEXTURE_KEYS}
    spec = procedural.TEXTURES[name.upper()]
    for key, value in params.items():  # one message per parameter, naming it
        try:
            spec.resolve({key: value})
        except OptionError as error:
            raise OptionError(f"texture {spec.name}: {error}") from None
    return Texture(spec.name, spec.resolve(params), channels)


@dataclass(frozen=True)
class AssetSettings:
    """One asset's settings: every key of :data:`SETTINGS` (``values``) and the textures to bake."""

    values: dict = field(hash=False)
    textures: tuple = ()

    def __getattr__(self, key):
        try:
            return self.__dict__["values"][key]
        except KeyError:
            raise AttributeError(key) from None

    def as_dict(self) -> dict:
        """Plain data (for record.json, a task for a worker, the settings hash)."""
        return {**self.values, "textures": [{"name": t.name, "channels": list(t.channels), **t.params}
                                           for t in self.textures]}

    def digest(self) -> str:
        """A hash of everything that decides the asset's outputs."""
        return hashlib.sha256(json.dumps(self.as_dict(), sort_keys=True, default=str).encode()).hexdigest()[:16]

    def mapping_options(self) -> mapping.MappingOptions:
        chosen = mapping.OLD_NAMES.get(self.mapping, self.mapping)
        options = mapping.MappingOptions(
            mapping="PLANAR" if chosen == "AUTO" else chosen, auto=chosen == "AUTO", axis=self.axis,
            origin=self.origin, uv_min=tuple(self.window[:2]), uv_max=tuple(self.window[2:]),
            tiles=tuple(self.tiles), mirror_u=self.mirror_u, fix_seams=self.seam_repair, fix_poles=self.pole_repair,
            caps=self.caps, cube_atlas=not self.cube_full, unwrap_preset=self.atlas_preset,
            respect_seams=not self.ignore_seams)
        options.check()
        return options

    def bump_settings(self) -> bump.BumpSettings:
        """The normal maps' settings; the distance stays None (each object's own) unless one is set."""
        return bump.BumpSettings(self.bump_distance, self.normal_space, self.normal_green)

    def frame_times(self) -> list:
        """``[(frame or None, t)]``: the still, or each frame of ``frames``."""
        if self.frames is None:
            return [(None, self.time)]
        start, end = self.frames
        return [(frame, frame * self.time_per_frame) for frame in range(start, end + 1)]


def check_values(values: dict) -> dict:
    """``values`` (keys of :data:`SETTINGS`) each checked: ``returns`` them converted; raises
    :class:`OptionError` for an unknown key or a wrong value (the message names the key)."""
    checked = {}
    for key, value in values.items():
        setting = BY_KEY.get(key)
        if setting is None:
            raise OptionError(f"unknown key '{key}'")
        checked[key] = setting.check(value)
    return checked


def resolve(layers, textures=None) -> AssetSettings:
    """The settings from ``layers`` (checked value dicts, later ones winning) over the defaults, with
    ``textures`` (a sequence of :class:`Texture`); the checks that join keys: raises :class:`OptionError`."""
    values = {setting.key: setting.default for setting in SETTINGS}
    for layer in layers:
        values.update(layer)
    textures = tuple(textures or ())
    if values["frames"] is not None:
        start, end = values["frames"]
        if end < start:
            raise OptionError(f"'frames' runs from a start to an end at or after it, not {list(values['frames'])}")
        if end - start >= 10000:
            raise OptionError("'frames' bakes at most 10000 frames at once")
    if values["bump_distance"] is not None and not any("NORMAL" in t.channels for t in textures):
        raise OptionError("'bump_distance' needs a texture with NORMAL among its channels")
    if values["voxel_size"] is not None and values["hypertexture"] is None:
        raise OptionError("'voxel_size' needs a hypertexture")
    if len({t.name for t in textures}) != len(textures):
        raise OptionError("each texture is baked once: a name appears twice in 'textures'")
    return AssetSettings(values, textures)


def from_dict(data: dict) -> AssetSettings:
    """:meth:`AssetSettings.as_dict` read back (a task handed to a worker), every value checked again."""
    data = dict(data)
    textures = [texture_from(table) for table in data.pop("textures", [])]
    return resolve([check_values(data)], textures)


def add_arguments(parser) -> None:
    """A command-line flag for each setting that has one (its help and limits from the declaration); a
    flag not given leaves its key out of the parsed arguments, so the job file's value stands."""
    import argparse  # noqa: PLC0415

    for setting in SETTINGS:
        if setting.option is None:
            continue
        common = {"dest": setting.key, "default": argparse.SUPPRESS, "help": setting.help.replace("%", "%%")}
        if setting.kind == "bool":
            parser.add_argument(setting.option, action="store_false" if setting.negate else "store_true", **common)
        elif setting.kind == "choice":
            parser.add_argument(setting.option, type=str.upper, choices=setting.choices, **common)
        elif setting.kind == "choices":
            parser.add_argument(setting.option, type=lambda text: [part.strip() for part in text.split(",")
                                                                   if part.strip()],
                                metavar=",".join(setting.choices[:2]) + ",...", **common)
        elif setting.kind in ("floats", "ints"):
            parser.add_argument(setting.option, type=float if setting.kind == "floats" else int,
                                nargs=setting.length, **common)
        else:
            parser.add_argument(setting.option, type={"int": int, "float": float}.get(setting.kind, str), **common)


def given(args) -> dict:
    """The settings the command line gave, checked (raises :class:`OptionError` naming the flag)."""
    found = {}
    for setting in SETTINGS:
        if setting.option is not None and hasattr(args, setting.key):
            try:
                found[setting.key] = setting.check(getattr(args, setting.key))
            except OptionError as error:
                raise OptionError(f"{setting.option}: {error}") from None
    return found
