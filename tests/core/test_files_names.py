# SPDX-License-Identifier: GPL-3.0-or-later
"""Names of output files made from what assets call themselves."""

import pytest

from addon.core import files


@pytest.mark.parametrize(("given", "safe"), [
    ("crate", "crate"), ("-rf x", "rf_x"), ("../../x", "______x"), ("a/b", "a_b"), ("stühle", "st_hle"),
    (".hidden", "_hidden"), ("", "asset"), ("..", "asset"), ("--", "asset"), ("x" * 300, "x" * files.MAX_NAME),
    ("C:\\evil", "C__evil"),
])
def test_safe_names_never_leave_the_folder_nor_read_as_options(given, safe):
    name = files.safe_name(given)
    assert name == safe
    assert not name.startswith("-") and "/" not in name and "\\" not in name and ".." not in name
