# SPDX-License-Identifier: GPL-3.0-or-later
"""Pictures that show a result at a glance: a UV layout drawn as an image, and a contact sheet of
pictures in rows with their labels (the demo's page). Images follow CONVENTIONS section 3: ``(H, W, C)
float32``, linear, row 0 at the bottom (v = 0)."""

import numpy as np

from .. import meshdata
from ..io import images
from . import raster

__all__ = ["layout_image", "contact_sheet", "BACKGROUND"]

BACKGROUND = (0.02, 0.02, 0.025)
FACE = (0.45, 0.5, 0.6)
EDGE = (0.95, 0.95, 0.95)


def layout_image(corner_uv, face_start, size: int = 512) -> np.ndarray:
    """The unit square of a UV layout as an image: every face filled, the outline of every face drawn
    (where a texel's face differs from its neighbour's), the rest dark. ``corner_uv (c, 2)``, ``face_start
    (f,)``; ``returns (size, size, 3) float32``. What lies outside the unit square is not shown."""
    corner_uv = np.asarray(corner_uv, dtype=np.float64)
    # The UV polygons' own triangles (a concave face's fan would paint over its neighbours).
    triangles = meshdata.polygon_triangles((corner_uv[:, 0], corner_uv[:, 1], np.zeros(corner_uv.shape[0])),
                                           np.asarray(face_start))
    face_of = np.repeat(np.arange(len(face_start)), meshdata.face_sizes(np.asarray(face_start),
                                                                        corner_uv.shape[0]) - 2)
    owner = np.full(size * size, -1, dtype=np.int64)
    for fragments in raster.iter_fragments(corner_uv[triangles], (size, size)):
        owner[fragments.texel] = face_of[fragments.triangle]
    grid = owner.reshape(size, size)
    picture = np.empty((size, size, 3), dtype=np.float32)
    picture[:] = BACKGROUND
    covered = grid >= 0
    picture[covered] = FACE
    outline = np.zeros_like(covered)
    across = grid[1:] != grid[:-1]  # neighbours one row apart, then one column apart, on different faces
    outline[1:] |= across
    outline[:-1] |= across
    along = grid[:, 1:] != grid[:, :-1]
    outline[:, 1:] |= along
    outline[:, :-1] |= along
    picture[outline & covered] = EDGE
    return picture


def contact_sheet(rows, cell: int = 256, gap: int = 8, label_height: int = 24) -> np.ndarray:
    """Rows of pictures side by side, each with its label above: ``rows`` is ``[(label, [picture or None,
    ...]), ...]`` (a None leaves its place empty); every picture is scaled to ``cell`` x ``cell``. ``returns
    (H, W, 3) float32``, row 0 at the bottom like any image here (so the first row is at the top)."""
    columns = max(len(pictures) for _, pictures in rows)
    width = gap + columns * (cell + gap)
    height = len(rows) * (label_height + cell + gap) + gap
    sheet = np.full((height, width, 3), 0.18, dtype=np.float32)
    for index, (label, pictures) in enumerate(rows):
        top = gap + index * (label_height + cell + gap)  # from the top of the sheet as shown
        for column, picture in enumerate(pictures):
            if picture is None:
                continue
            shown = images.resized(np.asarray(picture, dtype=np.float32)[:, :, :3], cell, cell)
            left = gap + column * (cell + gap)
            bottom = height - (top + label_height + cell)  # memory rows count from the bottom
            sheet[bottom:bottom + cell, left:left + cell] = shown
        sheet = images.with_text(sheet, gap, top + label_height - 6, label, label_height - 8)
    return sheet
