# SPDX-License-Identifier: GPL-3.0-or-later
"""textury.map_uv against the closed forms of CONVENTIONS section 2, written out here on their own, for every
analytic mapping, axis, origin and window: the operator users run, not a core twin of it."""

import itertools

import bpy
import numpy as np
import pytest
from mathutils import Matrix

from tests.blender.helpers import select_only, slow_arrays, uv_of

WINDOWS = (((0.0, 0.0), (1.0, 1.0)), ((0.25, 0.5), (0.75, 1.0)))
# Off the origin and stretched, so that every axis, the box centre and the object origin all differ.
OFFSET = (0.7, -1.3, 2.1)
STRETCH = (1.6, 0.9, 1.25)
# Each axis becomes +Z by a cyclic turn of the coordinates: X -> (y, z, x), Y -> (z, x, y).
TURN = {"Z": (0, 1, 2), "X": (1, 2, 0), "Y": (2, 0, 1)}
# Seen from the positive end of the axis: Z keeps (x, y), X keeps (y, z), Y keeps (x, z).
PLANAR_KEEP = {"Z": (0, 1), "X": (1, 2), "Y": (0, 2)}


def _sphere_object():
    bpy.ops.mesh.primitive_uv_sphere_add(segments=24, ring_count=12, radius=1.0)
    obj = bpy.context.active_object
    obj.data.transform(Matrix.Translation(OFFSET) @ Matrix.Diagonal((*STRETCH, 1.0)))
    select_only(obj)
    return obj


def _corners(obj):
    arrays = slow_arrays(obj.data)
    return arrays, arrays.positions[arrays.corner_vert].astype(np.float64)


def _to_window(unit, window):
    low, high = (np.asarray(corner) for corner in window)
    return low + (high - low) * unit


def _angle_u(x, y, mirror):
    """u = arccos(x / r) / 2 pi for y <= 0, 1 - arccos(x / r) / 2 pi for y > 0; mirrored: alpha / 2 pi."""
    r = np.hypot(x, y)
    t = np.arccos(np.clip(x / np.where(r > 0, r, 1.0), -1, 1)) / (2 * np.pi)
    u = np.where(y <= 0, t, 1 - t)
    return (1 - u) % 1.0 if mirror else u


def _same_on_the_circle(actual_u, expected_u, window_u):
    """u values equal up to whole turns of the window's width (seam repair shifts corners by one)."""
    width = window_u[1] - window_u[0]
    turns = (actual_u - expected_u) / width
    np.testing.assert_allclose(turns, np.round(turns), atol=2e-5)


@pytest.mark.parametrize(("axis", "window"), list(itertools.product("XYZ", WINDOWS)))
def test_planar_is_the_documented_formula(scene, axis, window):
    obj = _sphere_object()
    assert bpy.ops.textury.map_uv(mapping="PLANAR", axis=axis, uv_layer="Closed", uv_min=window[0],
                                  uv_max=window[1]) == {"FINISHED"}
    _, points = _corners(obj)
    keep = points[:, PLANAR_KEEP[axis]]
    unit = (keep - keep.min(axis=0)) / np.ptp(keep, axis=0)
    np.testing.assert_allclose(uv_of(obj.data, "Closed"), _to_window(unit, window), atol=2e-6)


def test_planar_along_y_reads_a_front_facing_sheet_unmirrored(scene):
    # A sheet facing -Y (Blender's front view): u follows +X and v follows +Z, and no face turns over.
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=4, y_subdivisions=3, size=2.0, rotation=(np.pi / 2, 0, 0))
    obj = bpy.context.active_object
    bpy.ops.object.transform_apply(rotation=True)
    assert bpy.ops.textury.map_uv(mapping="PLANAR", axis="Y", uv_layer="Front") == {"FINISHED"}
    _, points = _corners(obj)
    uv = uv_of(obj.data, "Front")
    np.testing.assert_allclose(uv[:, 0], (points[:, 0] + 1) / 2, atol=1e-6)
    np.testing.assert_allclose(uv[:, 1], (points[:, 2] + 1) / 2, atol=1e-6)


@pytest.mark.parametrize(("kind", "axis", "origin", "window", "mirror"),
                         list(itertools.product(("CYLINDRICAL", "SPHERICAL"), "XYZ", ("BOUNDS", "OBJECT"), WINDOWS,
                                           (False, True))))
def test_cylinder_and_sphere_are_the_documented_formulas(scene, kind, axis, origin, window, mirror):
    obj = _sphere_object()
    assert bpy.ops.textury.map_uv(mapping=kind, axis=axis, origin=origin, uv_layer="Closed", uv_min=window[0],
                                  uv_max=window[1], mirror_u=mirror, caps=False) == {"FINISHED"}
    arrays, points = _corners(obj)
    turned = points[:, TURN[axis]]
    low, high = turned.min(axis=0), turned.max(axis=0)
    centre = np.zeros(3)
    if origin == "BOUNDS":
        centre = (low + high) / 2
        if kind == "CYLINDRICAL":
            centre[2] = low[2]  # the cylinder's base: the bottom centre of the box
    x, y, z = (turned - centre).T
    u = _angle_u(x, y, mirror)
    if kind == "CYLINDRICAL":
        v = z / (high[2] - low[2])
    else:
        v = 0.5 + np.arcsin(np.clip(z / np.sqrt(x * x + y * y + z * z), -1, 1)) / np.pi
    actual = uv_of(obj.data, "Closed")
    np.testing.assert_allclose(actual[:, 1], _to_window(np.stack([u, v], 1), window)[:, 1], atol=2e-6)
    regular = np.hypot(x, y) > 1e-4 * np.abs(turned - centre).max()  # the poles take their face's u
    expected_u = _to_window(np.stack([u, v], 1), window)[:, 0]
    _same_on_the_circle(actual[regular, 0], expected_u[regular], (window[0][0], window[1][0]))
    # Seam repair: no face spans more than half a turn.
    sizes = np.diff(np.r_[arrays.face_start, len(arrays.corner_vert)])
    face = np.repeat(np.arange(len(sizes)), sizes)
    spread = np.zeros(len(sizes))
    np.maximum.at(spread, face, actual[:, 0])
    lowest = np.full(len(sizes), np.inf)
    np.minimum.at(lowest, face, actual[:, 0])
    assert ((spread - lowest) <= 0.5 * (window[1][0] - window[0][0]) + 1e-6).all()


# Cube sides seen from outside with +Z up: which coordinate each of u and v reads, rising or falling.
CUBE_SIDES = {  # side: ((coordinate, rising) for u, (coordinate, rising) for v)
    (0, +1): ((1, True), (2, True)), (0, -1): ((1, False), (2, True)),
    (1, +1): ((0, False), (2, True)), (1, -1): ((0, True), (2, True)),
    (2, +1): ((0, True), (1, True)), (2, -1): ((0, True), (1, False)),
}


@pytest.mark.parametrize("window", WINDOWS)
def test_cube_full_square_is_the_documented_projection(scene, window):
    obj = _sphere_object()
    assert bpy.ops.textury.map_uv(mapping="CUBE", cube_atlas=False, uv_layer="Closed", uv_min=window[0],
                                  uv_max=window[1]) == {"FINISHED"}
    arrays, points = _corners(obj)
    low, high = points.min(axis=0), points.max(axis=0)
    sizes = np.diff(np.r_[arrays.face_start, len(arrays.corner_vert)])
    normal = np.repeat(arrays.face_normals.astype(np.float64), sizes, axis=0)
    magnitude = np.abs(normal)
    dominant = np.where((magnitude[:, 0] >= magnitude[:, 1]) & (magnitude[:, 0] >= magnitude[:, 2]), 0,
                        np.where(magnitude[:, 1] >= magnitude[:, 2], 1, 2))
    sign = np.where(normal[np.arange(len(normal)), dominant] < 0, -1, 1)
    unit = np.empty((len(points), 2))
    for (axis, direction), reads in CUBE_SIDES.items():
        on_side = (dominant == axis) & (sign == direction)
        for k, (coordinate, rising) in enumerate(reads):
            share = (points[on_side, coordinate] - low[coordinate]) / (high[coordinate] - low[coordinate])
            unit[on_side, k] = share if rising else 1 - share
    np.testing.assert_allclose(uv_of(obj.data, "Closed"), _to_window(unit, window), atol=2e-6)
