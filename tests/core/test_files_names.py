# SPDX-License-Identifier: GPL-3.0-or-later
"""Names of output files made from what assets call themselves."""

import pytest

from addon.core.io import files


@pytest.mark.parametrize(("given", "safe"), [
    ("crate", "crate"), ("-rf x", "rf_x"), ("../../x", "______x"), ("a/b", "a_b"), ("stühle", "st_hle"),
    (".hidden", "_hidden"), ("", "asset"), ("..", "asset"), ("--", "asset"), ("x" * 300, "x" * files.MAX_NAME),
    ("C:\\evil", "C__evil"),
])
def test_safe_names_never_leave_the_folder_nor_read_as_options(given, safe):
    name = files.safe_name(given)
    assert name == safe
    assert not name.startswith("-") and "/" not in name and "\\" not in name and ".." not in name


def test_a_write_killed_midway_leaves_a_temporary_that_the_next_run_can_remove(tmp_path):
    """atomic_write's temporary file is what a SIGKILL leaves behind; discard_abandoned_writes removes it
    for that target only, and nothing else that merely looks alike."""
    import os  # noqa: PLC0415
    import tempfile  # noqa: PLC0415

    from addon.core.io import files  # noqa: PLC0415

    target = tmp_path / "report.json"
    handle, left = tempfile.mkstemp(prefix=".report-", suffix=".json", dir=tmp_path)  # as atomic_write makes it
    os.close(handle)
    keep = [tmp_path / ".report-notes.json", tmp_path / ".record-abcdefgh.json", tmp_path / "report.json"]
    for path in keep:
        path.write_text("{}")
    assert [str(p) for p in files.discard_abandoned_writes(target)] == [left]
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(p.name for p in keep)
