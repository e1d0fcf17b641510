# SPDX-License-Identifier: GPL-3.0-or-later
"""Leaving Edit Mode for the duration of a bulk edit, so mesh data is current and writes stick."""

import contextlib

import bpy


@contextlib.contextmanager
def object_mode_data(context):
    """Flush Edit Mode into the meshes, yield, then return every object to Edit Mode.

    Inside the block the selection of faces is in each mesh's ``.select_poly`` attribute and attribute
    writes are kept when Edit Mode is entered again. Outside Edit Mode it does nothing.
    """
    if context.mode != "EDIT_MESH":
        yield
        return
    bpy.ops.object.mode_set(mode="OBJECT")
    try:
        yield
    finally:
        bpy.ops.object.mode_set(mode="EDIT")
