# SPDX-License-Identifier: GPL-3.0-or-later
"""UV layouts drawn as pictures, and the contact sheet."""

import numpy as np

from addon.core.texture import sheet


def test_a_layout_is_drawn_where_its_faces_are_with_their_outlines():
    # Two squares side by side in the lower half of the unit square, sharing an edge at u = 0.5.
    uv = np.array([[0, 0], [0.5, 0], [0.5, 0.5], [0, 0.5], [0.5, 0], [1, 0], [1, 0.5], [0.5, 0.5]], dtype=float)
    picture = sheet.layout_image(uv, np.array([0, 4]), size=64)
    assert picture.shape == (64, 64, 3) and picture.dtype == np.float32
    np.testing.assert_allclose(picture[48, 10], sheet.BACKGROUND)  # the upper half: nothing there
    np.testing.assert_allclose(picture[16, 10], sheet.FACE)  # inside the left square (row 0 at the bottom)
    np.testing.assert_allclose(picture[16, 31], sheet.EDGE)  # where the two squares meet
    np.testing.assert_allclose(picture[16, 32], sheet.EDGE)
    assert (picture[:32, :] != np.asarray(sheet.BACKGROUND, np.float32)).any(axis=2).all()


def test_a_contact_sheet_puts_each_row_under_its_label():
    red = np.zeros((32, 32, 3), np.float32)
    red[:, :, 0] = 1.0
    page = sheet.contact_sheet([("first", [red, None]), ("second", [None, red])], cell=40, gap=4, label_height=20)
    assert page.shape == (2 * (20 + 40 + 4) + 4, 4 + 2 * (40 + 4), 3)
    shown = page[::-1]  # as the picture is shown, top row first
    np.testing.assert_allclose(shown[4 + 20 + 20, 4 + 20], [1, 0, 0], atol=1e-6)  # first row, first picture
    np.testing.assert_allclose(shown[4 + 20 + 20, 4 + 44 + 20], [0.18] * 3, atol=1e-6)  # its empty place
    np.testing.assert_allclose(shown[68 + 20 + 20, 4 + 44 + 20], [1, 0, 0], atol=1e-6)  # second row, second
    assert shown[4:24, 4:60].max() > 0.5  # the label's letters are written
