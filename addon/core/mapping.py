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

from .errors import OptionError
from .meshdata import MeshArrays, face_sizes, validate

TWO_PI = 2.0 * np.pi

MAPPINGS = ("PLANAR", "CYLINDRICAL", "SPHERICAL", "CUBE")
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
    return points.min(axis=0), points.max(axis=0)


def _normalise(values: np.ndarray, lo, hi) -> np.ndarray:
    """``(values - lo) / (hi - lo)`` per column; a column of zero extent maps to its centre, 0.5."""
    lo = np.asarray(lo, dtype=np.float64)
    extent = np.asarray(hi, dtype=np.float64) - lo
    out = np.full(values.shape, 0.5)
    np.divide(values - lo, extent, out=out, where=extent > 0)
    return out


def axis_frame(points: np.ndarray, axis: str = "Z") -> np.ndarray:
    """Rotate points so that the local ``axis`` becomes +Z (a cyclic permutation of the axes, det +1).

    ``points : (n, 3)``, ``returns (n, 3)`` (a view for 'Z', a copy otherwise).
    """
    if axis == "Z":
        return points
    if axis == "X":
        return points[:, [1, 2, 0]]
    if axis == "Y":
        return points[:, [2, 0, 1]]
    raise OptionError(f"axis must be one of {AXES}, not {axis!r}")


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
    keep = {"Z": [0, 1], "X": [1, 2], "Y": [0, 2]}.get(axis)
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
    normals = np.asarray(normals, dtype=np.float64)
    dominant = np.argmax(np.abs(normals), axis=1)
    negative = normals[np.arange(normals.shape[0]), dominant] < 0
    return (2 * dominant + negative).astype(np.int8)


# For each side: the two point coordinates that become (u, v) and their signs, so that every side reads
# unmirrored from outside the box with +Z up (the top from above with +Y up, the bottom from below).
_CUBE_PROJECTION = np.array(
    [
        [[1, +1], [2, +1]],  # +X: u = y, v = z
        [[1, -1], [2, +1]],  # -X: u = -y
        [[0, -1], [2, +1]],  # +Y: u = -x
        [[0, +1], [2, +1]],  # -Y: u = x (Blender's front view)
        [[0, +1], [1, +1]],  # +Z: u = x, v = y
        [[0, +1], [1, -1]],  # -Z: u = x, v = -y
    ]
)
# Atlas cell (column, row) of each side.
_CUBE_CELLS = np.array([[0, 0], [1, 0], [2, 0], [0, 1], [1, 1], [2, 1]])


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
    projection = _CUBE_PROJECTION[side]  # (n, 2, 2): coordinate index and sign for u and v
    rows = np.arange(points.shape[0])[:, None]
    coordinate = points[rows, projection[:, :, 0]]
    sign = projection[:, :, 1]
    low, high = lo[projection[:, :, 0]], hi[projection[:, :, 0]]
    if atlas:
        extent = float(np.max(hi - lo)) if points.size else 0.0
        extent = extent if extent > 0 else 1.0
        # Along a positive axis the distance from the low face, along a negative one from the high face.
        unit = np.where(sign > 0, coordinate - low, high - coordinate) / extent
        usable = CUBE_CELL - 2 * CUBE_CELL_MARGIN
        uv = (_CUBE_CELLS[side] * CUBE_CELL + CUBE_CELL_MARGIN) + usable * unit
    else:
        unit = _normalise(coordinate, low, high)
        uv = np.where(sign > 0, unit, 1.0 - unit)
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


def repair_seams(corner_u: np.ndarray, face_start: np.ndarray) -> np.ndarray:
    """Shift corners by +1 in every face that spans the wrap, so that no face's u range exceeds 0.5.

    ``corner_u : (c,)`` float, modified in place; NaN marks corners to ignore (poles).
    ``face_start : (f,) int``. ``returns (f,) bool``, the faces that were repaired.
    """
    if face_start.shape[0] == 0:
        return np.zeros(0, dtype=bool)
    high = np.fmax.reduceat(corner_u, face_start)
    low = np.fmin.reduceat(corner_u, face_start)
    seam_face = (high - low) > 0.5
    seam_corner = np.repeat(seam_face, face_sizes(face_start, corner_u.shape[0]))
    seam_corner &= corner_u < 0.5
    corner_u[seam_corner] += 1.0
    return seam_face


def repair_poles(corner_u: np.ndarray, pole_corner: np.ndarray, face_start: np.ndarray) -> int:
    """Give each pole corner the mean u of the other corners of its own face.

    ``corner_u : (c,)`` float, modified in place (pole entries may hold anything, NaN included);
    ``pole_corner : (c,) bool``. A face made only of pole corners gets u = 0.5. ``returns`` the number of
    corners repaired.
    """
    if not pole_corner.any():
        return 0
    sizes = face_sizes(face_start, corner_u.shape[0])
    regular = np.where(pole_corner, 0.0, corner_u)
    total = np.add.reduceat(regular, face_start)
    count = np.add.reduceat((~pole_corner).astype(np.int32), face_start)
    mean = np.full(total.shape, 0.5)
    np.divide(total, count, out=mean, where=count > 0)
    corner_u[pole_corner] = np.repeat(mean, sizes)[pole_corner]
    return int(np.count_nonzero(pole_corner))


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

    def check(self) -> None:
        """Raise :class:`OptionError` when a field is out of range."""
        for name, value, allowed in (
            ("mapping", self.mapping, MAPPINGS),
            ("axis", self.axis, AXES),
            ("origin", self.origin, ORIGINS),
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


def _used_vertices(mesh: MeshArrays) -> np.ndarray:
    used = np.zeros(mesh.positions.shape[0], dtype=bool)
    used[mesh.corner_vert] = True
    return used


def map_mesh(
    mesh: MeshArrays, options: MappingOptions, face_mask=None, out=None
) -> tuple[np.ndarray, MappingReport]:
    """Map a mesh's corners to UVs with every repair, as the operator and the batch pipeline do.

    ``mesh``: see :mod:`.meshdata`; ``face_mask : (f,) bool`` limits the work to some faces (Edit Mode's
    selection), whose vertices alone then define the bounds; ``out : (c, 2) float32``, the layer's current
    UVs, is written only at the mapped faces' corners (a new zero array when omitted).
    ``returns (corner_uv (c, 2) float32, report)``. Never returns NaN or infinity.
    """
    options.check()
    validate(mesh)
    if out is None:
        out = np.zeros((mesh.n_corners, 2), dtype=np.float32)
    target = mesh
    corner_index = None
    if face_mask is not None:
        face_mask = np.asarray(face_mask, dtype=bool)
        if not face_mask.any():
            return out, MappingReport(notes=["no faces selected"])
        if not face_mask.all():
            target, corner_index = select_faces(mesh, face_mask)
    report = MappingReport(faces=target.n_faces)
    uv = _map_corners(target, options, report)
    uv = to_window(uv, options.uv_min, options.uv_max) if options.mapping != "PLANAR" else uv
    uv *= np.asarray(options.tiles, dtype=np.float64)
    if corner_index is None:
        out[:] = uv
    else:
        out[corner_index] = uv
    return out, report


def _map_corners(mesh: MeshArrays, options: MappingOptions, report: MappingReport) -> np.ndarray:
    """Unit-square UVs per corner of ``mesh``: ``returns (c, 2) float64`` (before window and tiles)."""
    used = _used_vertices(mesh)
    positions = np.asarray(mesh.positions, dtype=np.float64)
    if options.mapping == "PLANAR":
        lo, hi = _box(positions[used], None)
        vertex_uv = planar(positions, options.axis, (lo, hi), options.uv_min, options.uv_max)
        return vertex_uv[mesh.corner_vert]
    if options.mapping == "CUBE":
        lo, hi = _box(positions[used], None)
        corner_normal = np.repeat(mesh.normals(), mesh.face_size(), axis=0)
        uv, _ = cube(positions[mesh.corner_vert], corner_normal, options.cube_atlas, (lo, hi))
        return uv

    frame = axis_frame(positions, options.axis)
    lo, hi = _box(frame[used], None)
    if options.origin == "BOUNDS":
        centre = (lo + hi) / 2
        if options.mapping == "CYLINDRICAL":
            centre[2] = lo[2]
        frame = frame - centre
        lo, hi = lo - centre, hi - centre
    if options.mapping == "CYLINDRICAL":
        vertex_uv = cylindrical(frame, height=float(hi[2] - lo[2]), mirror_u=options.mirror_u)
    else:
        vertex_uv = spherical(frame, mirror_u=options.mirror_u)
    corner_uv = vertex_uv[mesh.corner_vert]

    cap_face = np.zeros(mesh.n_faces, dtype=bool)
    if options.mapping == "CYLINDRICAL" and options.caps:
        axial = axis_frame(mesh.normals().astype(np.float64), options.axis)[:, 2]
        cap_face = np.abs(axial) >= CAP_NORMAL_MIN
        if cap_face.any():
            _map_caps(corner_uv, frame, mesh, cap_face, axial)
            report.cap_faces = int(np.count_nonzero(cap_face))
    sizes = mesh.face_size()
    side_corner = ~np.repeat(cap_face, sizes)
    corner_u = corner_uv[:, 0]
    pole_corner = np.zeros(mesh.n_corners, dtype=bool)
    if options.fix_poles:
        pole_corner = on_axis(frame)[mesh.corner_vert] & side_corner
    if options.fix_seams:
        # Caps and poles must not take part in the range test: mark them NaN, which fmin/fmax skip.
        ignored = pole_corner | ~side_corner
        saved = corner_u[ignored]
        corner_u[ignored] = np.nan
        report.seam_faces = int(np.count_nonzero(repair_seams(corner_u, mesh.face_start)))
        corner_u[ignored] = saved
    report.pole_corners = repair_poles(corner_u, pole_corner, mesh.face_start)
    return corner_uv


def _map_caps(corner_uv, frame, mesh: MeshArrays, cap_face, axial) -> None:
    """Lay the cylinder's caps out as discs above the side, like the lid and base of a labelled can.

    The side is squeezed into v in [0, 0.5]; the bottom cap (normal -axis) becomes a disc of radius 0.24
    about (0.25, 0.75) seen from below, the top cap one about (0.75, 0.75) seen from above.
    """
    corner_uv[:, 1] *= 0.5
    corner_cap = np.repeat(cap_face, mesh.face_size())
    cap_vert = mesh.corner_vert[corner_cap]
    xy = frame[cap_vert, :2]
    radius = float(np.hypot(xy[:, 0], xy[:, 1]).max())
    radius = radius if radius > 0 else 1.0
    bottom = np.repeat(axial < 0, mesh.face_size())[corner_cap]
    scale = 0.24 / radius
    disc = np.empty_like(xy)
    disc[:, 0] = np.where(bottom, 0.25, 0.75) + scale * xy[:, 0]
    disc[:, 1] = 0.75 + scale * np.where(bottom, -xy[:, 1], xy[:, 1])
    corner_uv[corner_cap] = disc


def solid_corners(mesh: MeshArrays, bounds=None) -> np.ndarray:
    """Solid-texture coordinates of every corner, over the used vertices' box: ``returns (c, 3) float32``."""
    validate(mesh)
    positions = np.asarray(mesh.positions, dtype=np.float64)
    if bounds is None:
        bounds = _box(positions[_used_vertices(mesh)], None)
    return solid(positions, bounds).astype(np.float32)[mesh.corner_vert]
