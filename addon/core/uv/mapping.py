# SPDX-License-Identifier: GPL-3.0-or-later
"""The documented texture mappings: planar, cylindrical, spherical, cube (box) and solid.

Formulas and frames follow CONVENTIONS.md sections 1 to 3 (object frame, +Z up). The point functions
(:func:`planar`, :func:`cylindrical`, :func:`spherical`, :func:`cube`, :func:`solid`) are the lecture's
formulas, vectorised; :func:`map_mesh` is the pipeline that the operator and the batch job call: it moves
points into the mapping's frame, evaluates the formula per vertex, gathers the result to face corners and
repairs what the formulas alone get wrong (faces across the seam, corners at the poles, cylinder caps).
"""

from dataclasses import dataclass, field

import numpy as np

from ..errors import DependencyError, MeshError, OptionError
from ..meshdata import MeshArrays, column_bounds, distinct, face_corners, face_sizes, validate
from ..meshdata import problems as meshdata_problems
from . import charts, distortion, unfold, unwrap

__all__ = ["axis_frame", "planar", "to_window", "cylindrical", "spherical", "on_axis", "cube", "solid", "wrap",
           "repair_seams", "repair_poles", "MappingOptions", "MappingReport", "select_faces", "map_mesh",
           "planar_formula", "solid_corners", "MAPPINGS", "OLD_NAMES", "ATLAS_PRESETS", "AXES", "ORIGINS"]

TWO_PI = 2.0 * np.pi

MAPPINGS = ("PLANAR", "CYLINDRICAL", "SPHERICAL", "CUBE", "UNFOLD", "ATLAS")
# Names that were used before and are still understood.
OLD_NAMES = {"XATLAS": "ATLAS"}
# The Atlas mapping's presets: FAST is Textury's projection charts (:mod:`.charts`), the others xatlas's.
ATLAS_PRESETS = ("FAST", *unwrap.PRESETS)
AXES = ("X", "Y", "Z")
ORIGINS = ("BOUNDS", "OBJECT")
WRAPS = ("REPEAT", "CLAMP", "MIRROR")

# Points closer to the axis than this fraction of the object's size count as on the axis (a pole).
AXIS_TOLERANCE = 1e-6
# A face whose unit normal has an axis component at least this large is a cylinder cap (about 11 degrees).
CAP_NORMAL_MIN = 0.98
# Cube atlas: six square cells of a third of the UV square, two rows, each shrunk by this margin per side.
CUBE_CELL = 1.0 / 3.0
CUBE_CELL_MARGIN = 0.01
# Cube sides in the order of their index: +X, -X, +Y, -Y, +Z, -Z.
CUBE_SIDES = ("+X", "-X", "+Y", "-Y", "+Z", "-Z")


def _as_points(points) -> np.ndarray:
    points = np.asarray(points, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] != 3:
        raise OptionError(f"points must have shape (n, 3), not {points.shape}")
    return points


def _box(points: np.ndarray, bounds) -> tuple[np.ndarray, np.ndarray]:
    """``(lo, hi)`` of a box: the given ``bounds`` ((2, k) min and max corners) or the points' own."""
    if bounds is not None:
        box = np.asarray(bounds, dtype=np.float64)
        return box[0], box[1]
    if points.shape[0] == 0:
        zeros = np.zeros(points.shape[1])
        return zeros, zeros
    return column_bounds(points)


def _normalise(values: np.ndarray, lo, hi) -> np.ndarray:
    """``(values - lo) / (hi - lo)`` per column; a column of zero extent maps to its centre, 0.5."""
    lo = np.asarray(lo, dtype=np.float64)
    extent = np.asarray(hi, dtype=np.float64) - lo
    out = np.full(values.shape, 0.5)
    np.divide(values - lo, extent, out=out, where=extent > 0)
    return out


# The cyclic permutation that turns each local axis into +Z (det +1), for the cylinder and the sphere.
_AXIS_ORDER = {"Z": [0, 1, 2], "X": [1, 2, 0], "Y": [2, 0, 1]}
# What the planar mapping keeps of a point, seen from the positive end of its axis (Y: Blender's front view).
_PLANAR_KEEP = {"Z": [0, 1], "X": [1, 2], "Y": [0, 2]}


def axis_frame(points: np.ndarray, axis: str = "Z") -> np.ndarray:
    """Rotate points so that the local ``axis`` becomes +Z (a cyclic permutation of the axes, det +1).

    ``points : (n, 3)``, ``returns (n, 3)`` (a view for 'Z', a copy otherwise).
    """
    if axis not in _AXIS_ORDER:
        raise OptionError(f"axis must be one of {AXES}, not {axis!r}")
    return points if axis == "Z" else points[:, _AXIS_ORDER[axis]]


def planar(points, axis="Z", bounds=None, uv_min=(0.0, 0.0), uv_max=(1.0, 1.0)) -> np.ndarray:
    """Planar mapping: drop ``axis`` and map the box affinely into the window ``[uv_min, uv_max]``.

    ``points : (n, 3)``; ``bounds``: ``(2, 3)`` or ``(2, 2)`` min and max corners of the unrolled
    rectangle (default: the points' own bounding box). Seen from the positive end of ``axis``, u runs to the
    right and v up: Z keeps (x, y), X keeps (y, z), Y keeps (x, z) (Blender's front view, from -Y).
    ``returns (n, 2) float64``::

        u = umin + (umax - umin) * (x - xmin) / (xmax - xmin)
        v = vmin + (vmax - vmin) * (y - ymin) / (ymax - ymin)
    """
    points = _as_points(points)
    keep = _PLANAR_KEEP.get(axis)
    if keep is None:
        raise OptionError(f"axis must be one of {AXES}, not {axis!r}")
    flat = points[:, keep]
    lo, hi = _box(points, bounds)
    if lo.shape[0] == 3:
        lo, hi = lo[keep], hi[keep]
    unit = _normalise(flat, lo, hi)
    return to_window(unit, uv_min, uv_max)


def to_window(unit_uv: np.ndarray, uv_min=(0.0, 0.0), uv_max=(1.0, 1.0)) -> np.ndarray:
    """Map coordinates from the unit square into the window ``[uv_min, uv_max]``; ``(n, 2) -> (n, 2)``."""
    uv_min = np.asarray(uv_min, dtype=np.float64)
    uv_max = np.asarray(uv_max, dtype=np.float64)
    return uv_min + (uv_max - uv_min) * unit_uv


def _angle_u(x: np.ndarray, y: np.ndarray, radius: np.ndarray, mirror_u: bool) -> np.ndarray:
    """The documented piecewise-arccos u; 0 where the radius is zero (a pole, repaired per corner)."""
    cosine = np.zeros_like(x)
    np.divide(x, radius, out=cosine, where=radius > 0)
    t = np.arccos(np.clip(cosine, -1.0, 1.0)) / TWO_PI
    if mirror_u:
        # u = alpha / 2 pi, readable from outside; alpha = 0 on +X gives 0, not 1.
        u = np.where(y < 0, 1.0 - t, t)
    else:
        u = np.where(y <= 0, t, 1.0 - t)
    u[radius <= 0] = 0.0
    return u


def cylindrical(points, height=None, mirror_u=False) -> np.ndarray:
    """Cylindrical mapping about +Z through the origin (the base centre): ``(n, 3) -> (n, 2) float64``.

    ``u = arccos(x / r) / 2 pi`` for ``y <= 0`` and ``1 - arccos(x / r) / 2 pi`` for ``y > 0``, with ``r`` each
    point's own radial distance; ``v = z / height``, ``height`` defaulting to the points' extent along Z.
    With ``mirror_u`` u becomes ``alpha / 2 pi``. Points on the axis get u = 0: :func:`map_mesh` replaces it.
    """
    points = _as_points(points)
    x, y, z = points[:, 0], points[:, 1], points[:, 2]
    radius = np.hypot(x, y)
    if height is None:
        height = float(np.ptp(z)) if z.size else 0.0
    uv = np.empty((points.shape[0], 2))
    uv[:, 0] = _angle_u(x, y, radius, mirror_u)
    uv[:, 1] = 0.0
    if height > 0:
        np.divide(z, height, out=uv[:, 1])
    return uv


def spherical(points, mirror_u=False) -> np.ndarray:
    """Spherical mapping about the origin: ``(n, 3) -> (n, 2) float64``.

    u as for :func:`cylindrical` with ``sqrt(x^2 + y^2)``; ``v = 0.5 + arcsin(z / r) / pi`` with ``r`` the
    point's distance from the origin. The origin itself gets v = 0.5 and points on the axis u = 0.
    """
    points = _as_points(points)
    x, y, z = points[:, 0], points[:, 1], points[:, 2]
    radial = np.hypot(x, y)
    radius = np.hypot(radial, z)
    sine = np.zeros_like(z)
    np.divide(z, radius, out=sine, where=radius > 0)
    uv = np.empty((points.shape[0], 2))
    uv[:, 0] = _angle_u(x, y, radial, mirror_u)
    uv[:, 1] = 0.5 + np.arcsin(np.clip(sine, -1.0, 1.0)) / np.pi
    return uv


def on_axis(points, tolerance=AXIS_TOLERANCE) -> np.ndarray:
    """Points on the Z axis, where the angle is undefined: ``(n, 3) -> (n,) bool``.

    "On" means closer than ``tolerance`` times the largest coordinate magnitude, so float32 meshes whose
    pole vertices carry rounding noise still count.
    """
    points = _as_points(points)
    scale = float(np.abs(points).max()) if points.size else 0.0
    return np.hypot(points[:, 0], points[:, 1]) <= tolerance * scale


def _cube_side(normals: np.ndarray) -> np.ndarray:
    """Index into :data:`CUBE_SIDES` of each normal's dominant axis; ties go to x, then y, then z."""
    normals = np.asarray(normals)
    x, y, z = normals[:, 0], normals[:, 1], normals[:, 2]
    ax, ay, az = np.abs(x), np.abs(y), np.abs(z)
    # Column by column: NumPy's argmax along a short axis is slow on millions of rows.
    along_x = (ax >= ay) & (ax >= az)
    along_y = ~along_x & (ay >= az)
    along_z = ~(along_x | along_y)
    negative = np.where(along_x, x, np.where(along_y, y, z)) < 0
    side = along_y.view(np.int8) * np.int8(2)
    side += along_z.view(np.int8) * np.int8(4)
    side += negative.view(np.int8)
    return side


# For each side: the two point coordinates that become (u, v) and their signs, so that every side reads
# unmirrored from outside the box with +Z up (the top from above with +Y up, the bottom from below).
_CUBE_PROJECTION = (
    ((1, +1), (2, +1)),  # +X: u = y, v = z
    ((1, -1), (2, +1)),  # -X: u = -y
    ((0, -1), (2, +1)),  # +Y: u = -x
    ((0, +1), (2, +1)),  # -Y: u = x (Blender's front view)
    ((0, +1), (1, +1)),  # +Z: u = x, v = y
    ((0, +1), (1, -1)),  # -Z: u = x, v = -y
)
# Atlas cell (column, row) of each side.
_CUBE_CELLS = np.array([[0, 0], [1, 0], [2, 0], [0, 1], [1, 1], [2, 1]])


def _cube_affine(lo, hi, atlas: bool) -> tuple[np.ndarray, np.ndarray]:
    """Each side's projection as an affine map ``uv = matrix @ p + offset``: ``returns ((6, 2, 3), (6, 2))``.

    Along a positive axis the coordinate is measured from the box's low face, along a negative one from
    its high face. In the atlas every side is scaled by the box's largest extent (uniform texel density)
    into its cell; otherwise each coordinate is normalised by its own extent onto [0, 1].
    """
    lo, hi = np.asarray(lo, dtype=np.float64), np.asarray(hi, dtype=np.float64)
    extent = hi - lo
    largest = float(extent.max()) if extent.size else 0.0
    largest = largest if largest > 0 else 1.0
    usable = CUBE_CELL - 2 * CUBE_CELL_MARGIN
    matrix = np.zeros((6, 2, 3))
    offset = np.zeros((6, 2))
    for side, projection in enumerate(_CUBE_PROJECTION):
        for k, (index, sign) in enumerate(projection):
            if atlas:
                scale = usable / largest
                start = -lo[index] if sign > 0 else hi[index]
                matrix[side, k, index] = sign * scale
                offset[side, k] = _CUBE_CELLS[side, k] * CUBE_CELL + CUBE_CELL_MARGIN + scale * start
            elif extent[index] > 0:
                matrix[side, k, index] = sign / extent[index]
                offset[side, k] = (-lo[index] if sign > 0 else hi[index]) / extent[index]
            else:
                offset[side, k] = 0.5
    return matrix, offset


def cube(points, normals, atlas=True, bounds=None) -> tuple[np.ndarray, np.ndarray]:
    """Box mapping: each point is projected along the dominant axis of its normal.

    ``points : (n, 3)``, ``normals : (n, 3)`` (the face normal for each corner, so that a face stays on one
    side). ``returns (uv (n, 2) float64, side (n,) int8)``, side indexing :data:`CUBE_SIDES`.

    With ``atlas`` each side lands in its own square cell (three columns, two rows of a third of the UV
    square, a small margin inside each cell), all scaled alike so texel density is uniform; without it
    every side covers the whole unit square, for tiling textures.
    """
    points = _as_points(points)
    lo, hi = _box(points, bounds)
    side = _cube_side(normals)
    matrix, offset = _cube_affine(lo, hi, atlas)
    uv = np.einsum("nij,nj->ni", matrix[side], points) + offset[side]
    return uv, side


def solid(points, bounds=None) -> np.ndarray:
    """Solid-texture coordinates: ``x -> u, y -> v, z -> w`` normalised to the box, ``(n, 3) -> (n, 3)``.

    ``bounds``: ``(2, 3)`` min and max corners (default: the points' own box). Outside the box the values
    continue linearly (a smaller box repeats a repeating texture over the object).
    """
    points = _as_points(points)
    lo, hi = _box(points, bounds)
    return _normalise(points, lo, hi)


def wrap(uv, mode="REPEAT", tiles=(1.0, 1.0), window=None) -> np.ndarray:
    """Texture coordinates as the texture reads them: tile, then wrap into [0, 1], then into a window.

    ``uv : (n, k)``; ``tiles``: repetitions per axis (the lecture's ``u' = (u * tiles) mod 1`` for REPEAT);
    ``mode``: 'REPEAT', 'CLAMP' (applied once, the edge continues) or 'MIRROR' (every other tile flipped);
    ``window``: ``((umin, vmin), (umax, vmax))``, the part of the texture to use ("enlarge and use a part").
    ``returns (n, k) float64`` in [0, 1] (or in the window).
    """
    uv = np.asarray(uv, dtype=np.float64)
    scaled = uv * np.asarray(tiles, dtype=np.float64)
    if mode == "REPEAT":
        out = np.mod(scaled, 1.0)
    elif mode == "CLAMP":
        out = np.clip(scaled, 0.0, 1.0)
    elif mode == "MIRROR":
        period = np.mod(scaled, 2.0)
        out = np.where(period <= 1.0, period, 2.0 - period)
    else:
        raise OptionError(f"wrap mode must be one of {WRAPS}, not {mode!r}")
    if window is not None:
        out = to_window(out, window[0], window[1])
    return out


# Faces with up to this many corners are reduced column by column; larger n-gons with reduceat.
_SMALL_FACE = 8


def _face_extremes(corner_u: np.ndarray, face_start: np.ndarray, sizes: np.ndarray):
    """Per-face max and min of ``corner_u`` ignoring NaN: ``returns ((f,), (f,))``.

    NumPy's reductions along a short axis (and ``reduceat``) are slow, so the corners are compared
    column by column instead: the j-th corner of every face at once, the last corner standing in for
    faces that have fewer than j + 1.
    """
    if sizes[0] == sizes[-1] and (sizes == sizes[0]).all() and sizes[0] <= _SMALL_FACE:
        by_face = corner_u.reshape(-1, int(sizes[0]))  # all faces alike: columns without a gather
        high, low = by_face[:, 0].copy(), by_face[:, 0].copy()
        for column in range(1, by_face.shape[1]):
            np.fmax(high, by_face[:, column], out=high)
            np.fmin(low, by_face[:, column], out=low)
        return high, low
    high = corner_u[face_start]
    low = high.copy()
    last = face_start + sizes - 1
    for column in range(1, min(int(sizes.max()), _SMALL_FACE)):
        values = corner_u[np.minimum(face_start + column, last)]
        np.fmax(high, values, out=high)
        np.fmin(low, values, out=low)
    large = np.flatnonzero(sizes > _SMALL_FACE)
    if large.size:
        corners = face_corners(face_start, sizes, large)
        counts = sizes[large]
        local_start = np.cumsum(counts) - counts
        high[large] = np.fmax.reduceat(corner_u[corners], local_start)
        low[large] = np.fmin.reduceat(corner_u[corners], local_start)
    return high, low


def repair_seams(corner_u: np.ndarray, face_start: np.ndarray, skip_faces=None) -> np.ndarray:
    """Shift corners by +1 in every face that spans the wrap, so that no face's u range exceeds 0.5.

    ``corner_u : (c,)`` float, modified in place; NaN marks corners to ignore (poles).
    ``face_start : (f,) int``; ``skip_faces : (f,) bool`` faces to leave alone (cylinder caps).
    ``returns (f,) bool``, the faces that were repaired.
    """
    if face_start.shape[0] == 0:
        return np.zeros(0, dtype=bool)
    sizes = face_sizes(face_start, corner_u.shape[0])
    high, low = _face_extremes(corner_u, face_start, sizes)
    seam_face = (high - low) > 0.5
    if skip_faces is not None:
        seam_face &= ~skip_faces
    # Few faces cross the seam: index their corners rather than masking every corner of the mesh.
    corners = face_corners(face_start, sizes, np.flatnonzero(seam_face))
    corners = corners[corner_u[corners] < 0.5]
    corner_u[corners] += 1.0
    return seam_face


def repair_poles(corner_u: np.ndarray, pole_corner: np.ndarray, face_start: np.ndarray) -> int:
    """Give each pole corner the mean u of the other corners of its own face.

    ``corner_u : (c,)`` float, modified in place (pole entries may hold anything, NaN included);
    ``pole_corner : (c,) bool``. A face made only of pole corners gets u = 0.5. ``returns`` the number of
    corners repaired.
    """
    poles = np.flatnonzero(pole_corner)
    if poles.size == 0:
        return 0
    sizes = face_sizes(face_start, corner_u.shape[0])
    faces = distinct(np.searchsorted(face_start, poles, side="right") - 1)
    corners = face_corners(face_start, sizes, faces)
    counts = sizes[faces]
    regular = ~pole_corner[corners]
    values = np.where(regular, corner_u[corners], 0.0)
    local_start = np.cumsum(counts) - counts
    total = np.add.reduceat(values, local_start)
    count = np.add.reduceat(regular.astype(np.int64), local_start)
    mean = np.full(total.shape, 0.5)
    np.divide(total, count, out=mean, where=count > 0)
    fill = np.repeat(mean, counts)
    corner_u[corners[~regular]] = fill[~regular]
    return int(poles.size)


@dataclass
class MappingOptions:
    """Everything :func:`map_mesh` needs besides the mesh; the operator's properties mirror these fields.

    ``uv_min``/``uv_max`` are the target window of the unit mapping and ``tiles`` then scales it (repeat
    is left to the image's REPEAT extension, so seam-repaired faces stay whole). ``origin`` applies to the
    cylinder (the bounding box's bottom centre, or the object origin) and the sphere (the box centre, or
    the object origin); planar and cube mappings always fit the bounding box.
    """

    mapping: str = "CYLINDRICAL"
    axis: str = "Z"
    origin: str = "BOUNDS"
    uv_min: tuple = (0.0, 0.0)
    uv_max: tuple = (1.0, 1.0)
    tiles: tuple = (1.0, 1.0)
    mirror_u: bool = False
    fix_seams: bool = True
    fix_poles: bool = True
    caps: bool = True
    cube_atlas: bool = True
    unwrap_preset: str = "FAST"
    respect_seams: bool = True
    auto: bool = False  # let AUTO choose the mapping (see auto.py); ``mapping`` is then not used

    def check(self) -> None:
        """Raise :class:`OptionError` when a field is out of range (an old mapping name becomes its new one)."""
        self.mapping = OLD_NAMES.get(self.mapping, self.mapping)
        for name, value, allowed in (
            ("mapping", self.mapping, MAPPINGS),
            ("axis", self.axis, AXES),
            ("origin", self.origin, ORIGINS),
            ("unwrap_preset", self.unwrap_preset, ATLAS_PRESETS),
        ):
            if value not in allowed:
                raise OptionError(f"{name} must be one of {allowed}, not {value!r}")
        numbers = np.array([*self.uv_min, *self.uv_max, *self.tiles], dtype=np.float64)
        if numbers.shape != (6,) or not np.isfinite(numbers).all():
            raise OptionError("uv_min, uv_max and tiles need two finite numbers each")
        if min(self.tiles) <= 0:
            raise OptionError("tiles must be positive")


@dataclass
class MappingReport:
    """What :func:`map_mesh` did, for the operator's report and the batch log."""

    faces: int = 0
    seam_faces: int = 0
    pole_corners: int = 0
    cap_faces: int = 0
    notes: list = field(default_factory=list)
    overlapping: int | None = None  # faces found lying over another when the mapping checked (None: not)

    def summary(self) -> str:
        parts = [f"{self.faces} faces"]
        if self.seam_faces:
            parts.append(f"{self.seam_faces} across the seam repaired")
        if self.pole_corners:
            parts.append(f"{self.pole_corners} pole corners repaired")
        if self.cap_faces:
            parts.append(f"{self.cap_faces} cap faces mapped as discs")
        return ", ".join(parts + self.notes)


def select_faces(mesh: MeshArrays, face_mask: np.ndarray) -> tuple[MeshArrays, np.ndarray]:
    """The sub-mesh of the faces in ``face_mask`` ((f,) bool), sharing the vertex array.

    ``returns (sub_mesh, corner_index)`` with ``corner_index : (k,) int64`` the sub-mesh corners' indices
    in the full mesh.
    """
    sizes = mesh.face_size()
    corner_mask = np.repeat(face_mask, sizes)
    kept_sizes = sizes[face_mask]
    face_start = (np.cumsum(kept_sizes) - kept_sizes).astype(np.int32)
    normals = None if mesh.face_normals is None else mesh.face_normals[face_mask]
    sub = MeshArrays(mesh.positions, mesh.corner_vert[corner_mask], face_start, normals, mesh.name)
    return sub, np.flatnonzero(corner_mask)


def _used_box(points: np.ndarray, used: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Bounding box of the used rows of ``points``, without copying when every row is used."""
    chosen = points if used.all() else points[used]
    return _box(chosen, None)


def map_mesh(
    mesh: MeshArrays, options: MappingOptions, face_mask=None, out=None, seams=None, progress=None, timeout=None,
    verify: bool = True,
) -> tuple[np.ndarray, MappingReport]:
    """Map a mesh's corners to UVs with every repair, as the operator and the batch pipeline do.

    ``mesh``: see :mod:`..meshdata`; ``face_mask : (f,) bool`` limits the work to some faces (Edit Mode's
    selection), whose vertices alone then define the bounds; ``out : (c, 2) float32``, the layer's current
    UVs, is written only at the mapped faces' corners (a new array when omitted). ``seams : (k, 2)``
    vertex pairs of marked seams (UNFOLD and ATLAS honour them when ``respect_seams``); ``progress`` as
    in :func:`unwrap.unwrap` (ATLAS only), like ``timeout`` (seconds; :class:`TimeoutError` past it).
    ``returns (corner_uv (c, 2) float32, report)``. Never returns NaN or infinity. With ``verify`` an
    unfolding or an atlas is checked for flipped, collapsed and overlapping faces: a broken unfolding is an
    error, a broken xatlas layout gives way to the Fast atlas (AUTO checks its candidates itself).

    The work is done per vertex in float64 chunks, gathered to corners in float32 straight into the
    output, and repaired only where repairs are needed, so memory stays near the size of the output.
    """
    options.check()
    if out is None:
        out = np.empty((mesh.n_corners, 2), dtype=np.float32)
    target, corner_index = mesh, None
    if face_mask is not None:
        face_mask = np.asarray(face_mask, dtype=bool)
        if not face_mask.any():
            return out, MappingReport(notes=["no faces selected"])
        if not face_mask.all():
            target, corner_index = select_faces(mesh, face_mask)
    used = validate(target)
    report = MappingReport(faces=target.n_faces)
    direct = corner_index is None and out.flags.c_contiguous and out.dtype == np.float32
    work = out if direct else np.empty((target.n_corners, 2), dtype=np.float32)
    if options.mapping in ("UNFOLD", "ATLAS"):
        _map_layout(target, used, options, report, work, seams if options.respect_seams else None, progress,
                    timeout, verify)
    else:
        _map_unit(target, used, options, report, work)
        if options.mapping == "CUBE" and options.cube_atlas:
            report.notes.append("six sides in cells a third of the square wide, three across and two up: the "
                                "top third of the square stays empty")
    # Window, then tiles: uv = tiles * (uv_min + (uv_max - uv_min) * unit), in place.
    tiles = np.asarray(options.tiles, dtype=np.float64)
    uv_min = np.asarray(options.uv_min, dtype=np.float64)
    scale = (np.asarray(options.uv_max, dtype=np.float64) - uv_min) * tiles
    shift = uv_min * tiles
    if (scale != 1).any():
        work *= scale.astype(np.float32)
    if (shift != 0).any():
        work += shift.astype(np.float32)
    if not direct:
        if corner_index is None:
            out[:] = work
        else:
            out[corner_index] = work
    return out, report


VERTEX_CHUNK = 1 << 16


def _chunks(n: int, size: int = VERTEX_CHUNK):
    for first in range(0, n, size):
        yield slice(first, min(n, first + size))


def _map_unit(mesh: MeshArrays, used, options: MappingOptions, report: MappingReport, work) -> None:
    """Unit-square UVs for every corner of ``mesh`` into ``work : (c, 2) float32`` (before window and tiles)."""
    positions = mesh.positions
    n_vert = positions.shape[0]
    if options.mapping == "CUBE":
        _map_cube(mesh, used, options, work)
        return
    raw_lo, raw_hi = _used_box(positions, used)
    permutation = _AXIS_ORDER[options.axis]
    lo, hi = np.asarray(raw_lo, dtype=np.float64)[permutation], np.asarray(raw_hi, dtype=np.float64)[permutation]
    centre = np.zeros(3)
    if options.mapping != "PLANAR" and options.origin == "BOUNDS":
        centre = (lo + hi) / 2
        if options.mapping == "CYLINDRICAL":
            centre[2] = lo[2]
    lo, hi = lo - centre, hi - centre
    # Poles are judged against the object's size in the mapping frame.
    pole_scale = AXIS_TOLERANCE * float(np.max(np.maximum(np.abs(lo), np.abs(hi))))
    cap_face = axial = None
    if options.mapping == "CYLINDRICAL" and options.caps:
        axial = mesh.normals()[:, permutation[2]]
        cap_face = np.abs(axial) >= CAP_NORMAL_MIN
        if not cap_face.any():
            cap_face = None
    vertex_uv = np.empty((n_vert, 2), dtype=np.float32)
    any_pole = False
    for chunk in _chunks(n_vert):
        if options.mapping == "PLANAR":  # the documented formula itself, over the used vertices' box
            vertex_uv[chunk] = planar(positions[chunk], options.axis, (raw_lo, raw_hi))
            continue
        frame = axis_frame(positions[chunk].astype(np.float64), options.axis) - centre
        if options.mapping == "CYLINDRICAL":
            uv = cylindrical(frame, height=float(hi[2] - lo[2]), mirror_u=options.mirror_u)
        else:
            uv = spherical(frame, mirror_u=options.mirror_u)
        if options.fix_poles:
            pole = np.hypot(frame[:, 0], frame[:, 1]) <= pole_scale
            if pole.any():
                any_pole = True
                uv[pole, 0] = np.nan  # the seam test skips NaN; the pole repair replaces it
        if cap_face is not None:
            uv[:, 1] *= 0.5  # the side makes room for the cap discs above it
        vertex_uv[chunk] = uv
    _gather_pairs(vertex_uv, mesh.corner_vert, work)
    if options.mapping == "PLANAR":
        return

    sizes = mesh.face_size()
    corner_u = work[:, 0]
    if options.fix_seams:
        report.seam_faces = int(np.count_nonzero(repair_seams(corner_u, mesh.face_start, cap_face)))
    if any_pole:
        report.pole_corners = repair_poles(corner_u, np.isnan(corner_u), mesh.face_start)
    if cap_face is not None:
        report.cap_faces = int(np.count_nonzero(cap_face))
        _map_caps(work, mesh, sizes, cap_face, axial, permutation, centre)


def _map_layout(mesh: MeshArrays, used, options: MappingOptions, report: MappingReport, work, seams, progress,
                timeout=None, verify=True) -> None:
    """UNFOLD or ATLAS into the unit square: the unfolding through the planar formula over its bounding
    square (one scale for both axes, so lengths keep their ratios), an atlas as it is packed. With
    ``verify`` the layout is checked (see :func:`map_mesh`)."""
    report.notes += meshdata_problems(mesh, used)
    if options.mapping == "UNFOLD":
        result = unfold.unfold(mesh.positions, mesh.corner_vert, mesh.face_start, seams, mesh.mesh_edges())
        xy = result.corner_xy
        low, high = column_bounds(xy)
        side = float((high - low).max()) or 1.0
        work[:] = planar_formula(xy, low, low + side)
        wrong = _layout_problems(mesh, work) if verify else None
        if wrong:
            raise MeshError(f"Unfolding '{mesh.name}' would leave {wrong}; the surface does not unroll into the "
                            "plane without folding over itself: try Atlas, or mark seams where it should be cut")
        report.notes.append(f"unrolled into {result.islands} island{'s' if result.islands != 1 else ''} "
                            f"with {result.cut_edges} seam edge{'s' if result.cut_edges != 1 else ''}")
        return
    if options.unwrap_preset != "FAST" and _xatlas_layout(mesh, options, report, work, seams, progress, timeout,
                                                          verify):
        return
    defaults = unwrap.UnwrapOptions()  # the same atlas resolution and padding as xatlas's
    charted = charts.layout(mesh, seams, defaults.resolution, defaults.padding, progress)
    work[:] = charted.corner_uv
    report.overlapping = charted.overlapping
    if verify:  # the charts' own check has searched for overlaps; flipped and collapsed faces are measured here
        summary = distortion.measure(mesh.positions, mesh.corner_vert, mesh.face_start, work, 0,
                                     mesh_edges=mesh.mesh_edges(), triangles=mesh.triangles()).summary()
        summary.overlapping = charted.overlapping
        wrong = _describe_problems(summary)
        if wrong:
            raise MeshError(f"The atlas of '{mesh.name}' would leave {wrong}; nothing was written")
    report.notes.append(f"projection charts: {charted.charts} charts, {100 * charted.utilization:.0f}% of the "
                        "square used")


def _xatlas_layout(mesh, options, report, work, seams, progress, timeout, verify) -> bool:
    """xatlas's layout into ``work``: ``returns`` whether it stands. With ``verify``, one that fails or leaves
    flipped, collapsed or overlapping faces does not (the note says why, and the Fast atlas takes over);
    without (AUTO, which checks its candidates itself) a failure is raised."""
    try:
        result = unwrap.unwrap(mesh.positions, mesh.corner_vert, mesh.face_start, seams,
                               unwrap.UnwrapOptions(preset=options.unwrap_preset), progress, timeout)
    except (MeshError, DependencyError) as error:
        if not verify:
            raise
        report.notes.append(f"xatlas failed ({error}), so the Fast atlas was used instead")
        return False
    work[:] = result.corner_uv
    # Measured once: its overlaps searched when verifying, its coverage for the note either way.
    measured = distortion.measure(mesh.positions, mesh.corner_vert, mesh.face_start, work,
                                  distortion.OVERLAP_RESOLUTION if verify else 0, mesh_edges=mesh.mesh_edges(),
                                  triangles=mesh.triangles())
    wrong = _describe_problems(measured.summary()) if verify else None
    if wrong:
        report.notes.append(f"xatlas left {wrong} after {result.tries} tr{'ies' if result.tries > 1 else 'y'}, "
                            "so the Fast atlas was used instead")
        return False
    report.notes.append(f"xatlas: {result.charts} charts, {100 * measured.usage:.0f}% of the square used")
    if result.split_faces:
        report.notes.append(f"{result.split_faces} polygons kept whole across chart borders")
    if result.tries > 1:
        report.notes.append(f"{result.tries} tries")
    return True


def _layout_problems(mesh: MeshArrays, corner_uv) -> str | None:
    """What is wrong with a layout, as words ('3 flipped and 12 overlapping faces'), or None when no face is
    flipped, collapsed or lying over another."""
    return _describe_problems(distortion.measure(mesh.positions, mesh.corner_vert, mesh.face_start, corner_uv,
                                                 mesh_edges=mesh.mesh_edges(), triangles=mesh.triangles()).summary())


def _describe_problems(summary) -> str | None:
    """A summary's flipped, collapsed and overlapping faces in words, or None when it has none."""
    if summary.clean:
        return None
    parts = [f"{count} {kind}" for count, kind in ((summary.flipped, "flipped"), (summary.degenerate, "collapsed"),
                                                   (summary.overlapping, "overlapping")) if count]
    return " and ".join([", ".join(parts[:-1]), parts[-1]] if len(parts) > 1 else parts) + " faces"


def planar_formula(xy, low, high, uv_min=(0.0, 0.0), uv_max=(1.0, 1.0)) -> np.ndarray:
    """The documented planar formula: ``u = umin + (umax - umin) (x - xmin) / (xmax - xmin)``, likewise v.

    ``xy : (n, 2)``, ``low``/``high``: (xmin, ymin), (xmax, ymax); ``returns (n, 2) float64``.
    """
    low = np.asarray(low, dtype=np.float64)
    span = np.asarray(high, dtype=np.float64) - low
    span = np.where(span > 0, span, 1.0)
    uv_min = np.asarray(uv_min, dtype=np.float64)
    return uv_min + (np.asarray(uv_max, dtype=np.float64) - uv_min) * (np.asarray(xy, dtype=np.float64) - low) / span


def _gather_pairs(vertex_uv: np.ndarray, corner_vert: np.ndarray, work: np.ndarray) -> None:
    """``work[i] = vertex_uv[corner_vert[i]]`` for (n, 2) float32 rows, moved as single 8-byte items
    (a 1-D take is several times faster than ``take(axis=0)`` on pairs). The indices were validated, and
    ``mode='clip'`` keeps NumPy from buffering the output in a temporary copy."""
    pairs = vertex_uv.view(np.float64).reshape(-1)
    target = work.view(np.float64).reshape(-1)
    # In chunks: take() converts int32 indices to intp, a temporary as large as the indices otherwise.
    for chunk in _chunks(corner_vert.shape[0], 4 * VERTEX_CHUNK):
        np.take(pairs, corner_vert[chunk], out=target[chunk], mode="clip")


def _map_caps(work, mesh: MeshArrays, sizes, cap_face, axial, permutation, centre) -> None:
    """Lay the cylinder's caps out as discs above the side, like the lid and base of a labelled can.

    The side has been squeezed into v in [0, 0.5]; the bottom cap (normal -axis) becomes a disc of radius
    0.24 about (0.25, 0.75) seen from below, the top cap one about (0.75, 0.75) seen from above.
    """
    faces = np.flatnonzero(cap_face)
    corners = face_corners(mesh.face_start, sizes, faces)
    xy = mesh.positions[mesh.corner_vert[corners]].astype(np.float64)[:, permutation[:2]] - centre[:2]
    radius = float(np.hypot(xy[:, 0], xy[:, 1]).max())
    radius = radius if radius > 0 else 1.0
    bottom = np.repeat(axial[faces] < 0, sizes[faces])
    scale = 0.24 / radius
    work[corners, 0] = np.where(bottom, 0.25, 0.75) + scale * xy[:, 0]
    work[corners, 1] = 0.75 + scale * np.where(bottom, -xy[:, 1], xy[:, 1])


def _map_cube(mesh: MeshArrays, used, options: MappingOptions, work) -> None:
    """Box mapping of every corner by its face's dominant normal axis.

    Every side's u and v each read one coordinate (see :data:`_CUBE_PROJECTION`), so per corner the
    work is: look up the side's coordinate index, scale and offset in small tables, gather that one
    coordinate from the flat position array, and combine, in cache-sized chunks of corners.
    """
    lo, hi = _used_box(mesh.positions, used)
    matrix, offset = _cube_affine(lo, hi, options.cube_atlas)
    # Per side and output: which coordinate is read and with what factor (the row's one non-zero).
    coordinate = np.array([[projection[k][0] for k in range(2)] for projection in _CUBE_PROJECTION])
    factor = np.take_along_axis(matrix, coordinate[:, :, None], axis=2)[:, :, 0].astype(np.float32)
    offset = offset.astype(np.float32)
    flat_positions = np.ascontiguousarray(mesh.positions, dtype=np.float32).reshape(-1)
    corner_side = np.repeat(_cube_side(mesh.normals()), mesh.face_size())
    tables = [(coordinate[:, k].astype(np.intp), np.ascontiguousarray(factor[:, k]),
               np.ascontiguousarray(offset[:, k])) for k in range(2)]
    for chunk in _chunks(mesh.n_corners, 4 * VERTEX_CHUNK):
        base = mesh.corner_vert[chunk].astype(np.intp) * 3
        side = corner_side[chunk].astype(np.intp)  # once, not once per lookup
        for k, (coordinate_of, factor_of, offset_of) in enumerate(tables):
            # mode="wrap" skips the bounds checks: every index was validated or comes from the tables.
            index = np.take(coordinate_of, side, mode="wrap")
            index += base
            value = np.take(flat_positions, index, mode="wrap")
            value *= np.take(factor_of, side, mode="wrap")
            value += np.take(offset_of, side, mode="wrap")
            work[chunk, k] = value


def solid_corners(mesh: MeshArrays, bounds=None) -> np.ndarray:
    """Solid-texture coordinates of every corner, over the used vertices' box: ``returns (c, 3) float32``."""
    used = validate(mesh)
    positions = np.asarray(mesh.positions, dtype=np.float64)
    if bounds is None:
        bounds = _used_box(positions, used)
    return solid(positions, bounds).astype(np.float32)[mesh.corner_vert]
