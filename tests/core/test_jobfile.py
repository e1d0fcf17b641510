# SPDX-License-Identifier: GPL-3.0-or-later
"""Job files, the settings declaration and asset ids: checked before any Blender process starts."""

from pathlib import Path

import pytest

from addon.batch import assets, jobfile, settings
from addon.core.errors import OptionError

ROOT = Path(__file__).resolve().parents[2]
JOB = ROOT / "samples" / "job.toml"


def test_the_sample_job_gives_each_sample_what_its_overrides_say():
    job = jobfile.load(JOB)
    can = job.settings_for("can.obj")
    assert (can.mapping, can.mirror_u, can.textures) == ("CYLINDRICAL", True, ())
    crate = job.settings_for("crate.obj")
    assert crate.mapping == "CUBE" and [t.name for t in crate.textures] == ["WOOD"]
    assert crate.textures[0].channels == ("COLOR", "SPECULAR", "NORMAL")
    # Overrides apply in order: globe* makes it spherical, globe_ico.* then adds granite.
    ico = job.settings_for("globe_ico.obj")
    assert ico.mapping == "SPHERICAL" and ico.mirror_u and [t.name for t in ico.textures] == ["GRANITE"]
    assert job.settings_for("sign.obj").window == (0.0, 0.0, 1.0, 0.5)
    assert job.settings_for("monkey.obj").mapping == "AUTO"  # the top level's
    assert job.settings_for("other/thing.fbx").resolution == 256
    assert Path(can.grid) == ROOT / "samples" / "uv_grid.png"  # relative to the job file
    # Every texture parameter is there, defaults filled in and checked.
    assert set(crate.textures[0].params) == {p.name for p in __import__("addon.core.texture.procedural", fromlist=["x"])
                                             .TEXTURES["WOOD"].params}


@pytest.mark.parametrize(("text", "line", "says"), [
    ("mapping = 'CUBE'\nresolutoin = 64\n", 2, "unknown key 'resolutoin'"),
    ("resolution = '64'\n", 1, "'resolution' takes a whole number"),
    ("resolution = 0\n", 1, "'resolution' must be from 1 to 16384"),
    ("\n\nmargin = 1.5\n", 3, "'margin' takes a whole number"),
    ("mirror_u = 1\n", 1, "'mirror_u' takes true or false"),
    ("mapping = 'CONE'\n", 1, "'mapping' takes one of PLANAR"),
    ("tiles = [1, 2, 3]\n", 1, "'tiles' takes a list of 2 numbers"),
    ("outputs = ['MESH', 'USD']\n", 1, "USD is not one"),
    ("[[textures]]\nname = 'MARBLE'\nscale = -4\n", 3, "texture MARBLE: 'scale'"),
    ("[[textures]]\nname = 'MARBLE'\nveins = 3\n", 3, "MARBLE has no parameter veins"),
    ("[[textures]]\nname = 'PLAID'\n", 2, "'name' takes one of"),
    ("[[textures]]\nname = 'WOOD'\nchannels = ['COLOR', 'GLOSS']\n", 3, "GLOSS is not one"),
    ("[[override]]\nmapping = 'CUBE'\n", 1, "needs 'match'"),
    ("[[override]]\nmatch = '*.fbx'\n\nresolution = 99999\n", 4, "'resolution' must be"),
    ("[[override]]\nmatch = 'a'\n[[override]]\nmatch = 'b'\nmagic = 1\n", 5, "unknown key 'magic'"),
    ("[[override]]\nmatch = 'a'\n[[override.textures]]\nname = 'WOOD'\nrings = 1e9\n", 5, "texture WOOD"),
    ("mapping = 'CUBE'\nresolution = = 3\n", 2, "not valid TOML"),
])
def test_each_mistake_is_named_with_its_line(text, line, says):
    with pytest.raises(jobfile.JobFileError) as caught:
        jobfile.parse(text, "job.toml")
    message = str(caught.value)
    assert says in message and (f"line {line}" in message or f"line {line}," in message), message


def test_keys_that_do_not_fit_together_are_refused_when_settings_are_made():
    job = jobfile.parse("frames = [10, 2]\n")
    with pytest.raises(OptionError, match="'frames' runs from a start to an end"):
        job.settings_for("a.obj")
    with pytest.raises(OptionError, match="'bump_distance' needs a texture with NORMAL"):
        jobfile.parse("bump_distance = 0.1\n[[textures]]\nname = 'WOOD'\n").settings_for("a.obj")
    with pytest.raises(OptionError, match="'voxel_size' needs a hypertexture"):
        jobfile.parse("voxel_size = 0.1\n").settings_for("a.obj")


def test_flags_win_over_the_file_and_its_overrides():
    from scripts import batch  # noqa: PLC0415

    job = jobfile.load(JOB)
    args = batch.parser_for().parse_args(["x", "--out", "o", "--mapping", "planar", "--resolution", "64",
                                          "--no-caps", "--channels", "color"])
    crate = job.settings_for("crate.obj", settings.given(args), batch.flag_textures(args))
    assert (crate.mapping, crate.resolution, crate.caps) == ("PLANAR", 64, False)
    assert crate.textures[0].name == "WOOD" and crate.textures[0].channels == ("COLOR",)
    assert crate.preview == 256  # not given: the file's
    unset = batch.parser_for().parse_args(["x", "--out", "o"])
    assert settings.given(unset) == {}  # no flag, no key: the file's values stand
    with pytest.raises(OptionError, match="--resolution: 'resolution' must be"):
        settings.given(batch.parser_for().parse_args(["x", "--out", "o", "--resolution", "0"]))


def test_settings_round_trip_and_hash_what_decides_the_outputs():
    job = jobfile.load(JOB)
    crate = job.settings_for("crate.obj")
    again = settings.from_dict(crate.as_dict())
    assert again.as_dict() == crate.as_dict() and again.digest() == crate.digest()
    assert job.settings_for("monkey.obj").digest() == job.settings_for("ring.obj").digest()  # the same settings
    changed = settings.resolve([{**crate.values, "margin": 4}], crate.textures)
    assert changed.digest() != crate.digest()
    options = crate.mapping_options()
    assert (options.mapping, options.auto, options.cube_atlas) == ("CUBE", False, True)
    auto = job.settings_for("monkey.obj").mapping_options()
    frames = job.settings_for("x.obj", {"frames": (2, 4)}).frame_times()
    assert auto.auto and [frame for frame, _ in frames] == [2, 3, 4]
    assert [t for _, t in frames] == pytest.approx([2 / 24, 3 / 24, 4 / 24])


def test_asset_ids_are_safe_unique_and_stable(tmp_path):
    for relative in ("a/chair.obj", "b/chair.obj", "crate.obj", "crate.fbx", "-rf x.obj", "stühle.obj",
                     "deep/er/odd ..name.glb", "A_chair.obj", ".hidden/skip.obj", "notes.txt"):
        path = tmp_path / relative
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text("")
    found = assets.collect([tmp_path])
    ids = {asset.relative: asset.id for asset in found}
    # 'A_chair' and 'a/chair' meet without regard to case: each gets its format, then a number.
    assert ids == {"-rf x.obj": "rf_x", "A_chair.obj": "A_chair_obj", "a/chair.obj": "a_chair_obj_2",
                   "b/chair.obj": "b_chair", "crate.fbx": "crate_fbx", "crate.obj": "crate_obj",
                   "deep/er/odd ..name.glb": "deep_er_odd___name", "stühle.obj": "st_hle"}
    assert len({i.lower() for i in ids.values()}) == len(ids)  # unique, whatever the file system's case
    assert all(i[0] not in "-." and "/" not in i for i in ids.values())
    assert [a.id for a in assets.collect([tmp_path])] == [a.id for a in found]  # the same every run
    assert [a.relative for a in assets.collect([tmp_path], only="*chair*")] == ["A_chair.obj", "a/chair.obj",
                                                                                 "b/chair.obj"]
    assert [a.relative for a in assets.collect([tmp_path], only="a/*")] == ["a/chair.obj"]


def test_the_readme_shows_the_sample_job_in_full():
    readme = (ROOT / "README.md").read_text()
    assert "```toml\n" + JOB.read_text() + "```" in readme
    for setting in settings.SETTINGS:  # every key is in the reference, with its explanation beside it
        assert f"\n{setting.key} = " in JOB.read_text() or f"\n# {setting.key} = " in JOB.read_text(), setting.key


def test_every_flag_has_its_help():
    from scripts import batch  # noqa: PLC0415

    text = batch.parser_for().format_help()
    for setting in settings.SETTINGS:
        assert setting.option in text, setting.option
    assert "2 % of each object's size" in " ".join(text.split())  # a per cent sign in a help text
