# SPDX-License-Identifier: GPL-3.0-or-later
"""How much a UV layout distorts the surface: per-face metrics from the Jacobian, and their summaries.

For each triangle, the map from texture space to the surface, ``S(u, v)``, is affine; its Jacobian
``[dS/du, dS/dv]`` (3 x 2) has singular values ``G >= g`` (Sander, Snyder, Gortler, Hoppe, "Texture
mapping progressive meshes", 2001). From them:

- L2 stretch ``sqrt((G^2 + g^2) / 2)`` and Linf stretch ``G`` (1 for an isometry, larger where the texture
  is stretched thin over the surface);
- area distortion ``G * g`` (surface area per unit of texture area);
- angle (conformal) distortion ``G / g`` (1 when angles are kept).

Stretch is normalised by the layout's overall scale, ``sqrt(texture area / surface area)``, so a layout that
is an isometry up to one uniform scale (what fitting into the unit square does) measures exactly 1.
Polygons are measured on the triangles that tile them (:func:`meshdata.polygon_triangles`: the fan from
the first corner, or ears where a concave polygon's fan would reach outside it); a face's value is the
worst (or, for L2, the area-weighted mean square) of its triangles'.
"""

from dataclasses import dataclass

import numpy as np

from .. import meshdata
from ..errors import OptionError
from . import overlap

__all__ = ["DEGENERATE_SHARE", "triangle_jacobians", "Summary", "Distortion", "measure", "overlapping_faces",
           "seam_edges", "seam_length", "face_colours", "OVERLAP_RESOLUTION"]

# A UV triangle with less than this share of the texture area its surface area deserves (at the layout's
# overall scale) counts as collapsed: it shows no texture.
DEGENERATE_SHARE = 1e-6
# Overlaps are found exactly (see :mod:`.overlap`); this resolution sets their depth tolerance (a thousandth
# of one of its texels). 2048 is the finest resolution most bakes use; a bake at a finer one passes its own.
OVERLAP_RESOLUTION = 2048
# Triangles measured at a time (their temporaries stay in cache).
TRIANGLE_CHUNK = 1 << 15


def triangle_jacobians(points, uvs) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Raw (unnormalised) singular values of each triangle's texture-to-surface map.

    ``points : (t, 3, 3)`` surface corners, ``uvs : (t, 3, 2)`` their UVs; ``returns (G (t,), g (t,),
    signed texture area (t,), surface area (t,))`` float64. Where the UV triangle has no area, G and g
    are infinite (the texture is squeezed to nothing) and the signed area is 0.
    """
    points = np.asarray(points, dtype=np.float64)
    uvs = np.asarray(uvs, dtype=np.float64)
    # Component by component: cross products and dot products of (t, 3) arrays along their short axis are
    # several times slower.
    e1 = [points[:, 1, k] - points[:, 0, k] for k in range(3)]
    e2 = [points[:, 2, k] - points[:, 0, k] for k in range(3)]
    d1u, d1v = uvs[:, 1, 0] - uvs[:, 0, 0], uvs[:, 1, 1] - uvs[:, 0, 1]
    d2u, d2v = uvs[:, 2, 0] - uvs[:, 0, 0], uvs[:, 2, 1] - uvs[:, 0, 1]
    det = d1u * d2v - d1v * d2u
    cx = e1[1] * e2[2] - e1[2] * e2[1]
    cy = e1[2] * e2[0] - e1[0] * e2[2]
    cz = e1[0] * e2[1] - e1[1] * e2[0]
    surface = 0.5 * np.sqrt(cx * cx + cy * cy + cz * cz)
    inverse = np.zeros_like(det)
    usable = det != 0
    np.divide(1.0, det, out=inverse, where=usable)
    su = [(e1[k] * d2v - e2[k] * d1v) * inverse for k in range(3)]  # dS/du
    sv = [(e2[k] * d1u - e1[k] * d2u) * inverse for k in range(3)]  # dS/dv
    a = su[0] * su[0] + su[1] * su[1] + su[2] * su[2]
    b = su[0] * sv[0] + su[1] * sv[1] + su[2] * sv[2]
    c = sv[0] * sv[0] + sv[1] * sv[1] + sv[2] * sv[2]
    root = np.sqrt((a - c) ** 2 + 4 * b * b)
    big = np.sqrt(np.maximum((a + c + root) / 2, 0))
    small = np.sqrt(np.maximum((a + c - root) / 2, 0))
    big[~usable] = np.inf
    small[~usable] = np.inf
    return big, small, 0.5 * det, surface


@dataclass
class Summary:
    """One layout's distortion in a few numbers (see the module docstring for the definitions)."""

    l2: float               # Sander's L2 stretch over the surface (area-weighted root mean square)
    linf: float             # the largest stretch of any face
    angle_mean: float       # area-weighted mean of G / g
    angle_max: float
    area_mean: float        # area-weighted mean of max(G g, 1 / (G g)): 1 when every face keeps its share
    share_distorted: float  # share of the faces whose stretch leaves [1 / threshold, threshold]
    threshold: float
    faces: int
    flipped: int            # faces whose UV winding is reversed
    degenerate: int         # faces whose UVs have (next to) no area: collapsed
    overlapping: int        # faces whose UVs overlap another face's
    overlap_area: float = 0.0   # the share of the surface on overlapping faces
    usage: float = 0.0          # the share of the layout's bounding square that the faces cover

    @property
    def clean(self) -> bool:
        """No flipped, degenerate or overlapping faces."""
        return not (self.flipped or self.degenerate or self.overlapping)

    def describe(self) -> str:
        text = (f"L2 stretch {self.l2:.3f}, max {self.linf:.3f}, angle {self.angle_mean:.3f}, "
                f"area {self.area_mean:.3f}, {100 * self.share_distorted:.1f}% of faces beyond {self.threshold:g}, "
                + (f"{100 * self.usage:.0f}% of its square used" if self.usage <= 1 + 1e-9 else
                   f"its faces cover their square {self.usage:.1f} times over"))
        problems = [f"{n} {label}" for n, label in ((self.flipped, "flipped"), (self.degenerate, "collapsed"),
                                                     (self.overlapping, "overlapping")) if n]
        if not problems:
            return text + "; no flipped, collapsed or overlapping face"
        overlap_text = f" ({100 * self.overlap_area:.1f}% of the surface)" if self.overlapping else ""
        return text + f"; {', '.join(problems)} faces{overlap_text}"


@dataclass
class Distortion:
    """Per-face metrics of one UV layout: arrays of shape ``(f,)`` float64 unless noted.

    ``stretch_max`` / ``stretch_min`` are the normalised singular values (worst over the face's
    triangles), ``l2`` the normalised L2 stretch, ``angle`` G / g, ``area_ratio`` the normalised G g;
    ``flipped``, ``degenerate``, ``overlapping`` are bool. ``scale`` is the normalisation factor.
    """

    surface_area: np.ndarray
    uv_area: np.ndarray
    stretch_max: np.ndarray
    stretch_min: np.ndarray
    l2: np.ndarray
    angle: np.ndarray
    area_ratio: np.ndarray
    flipped: np.ndarray
    degenerate: np.ndarray
    overlapping: np.ndarray
    scale: float
    usage: float = 0.0
    triangles: np.ndarray | None = None  # (t, 3) the corners of the triangles measured

    def summary(self, threshold: float = 1.25) -> Summary:
        good = ~self.degenerate
        weight = np.where(good, self.surface_area, 0.0)
        total = weight.sum()

        def mean(values):
            return float(np.sum(np.where(good, values, 0.0) * weight) / total) if total > 0 else float("inf")

        def worst(values):
            return float(values[good].max()) if good.any() else float("inf")

        area = np.where(good, np.maximum(self.area_ratio, 1 / np.maximum(self.area_ratio, 1e-300)), 0.0)
        distorted = ~good | (self.stretch_max > threshold) | (self.stretch_min < 1 / threshold)
        faces = self.surface_area.shape[0]
        return Summary(
            l2=float(np.sqrt(mean(self.l2 ** 2))), linf=worst(self.stretch_max), angle_mean=mean(self.angle),
            angle_max=worst(self.angle), area_mean=mean(area),
            share_distorted=float(distorted.mean()) if faces else 0.0, threshold=float(threshold), faces=faces,
            flipped=int(np.count_nonzero(self.flipped)), degenerate=int(np.count_nonzero(self.degenerate)),
            overlapping=int(np.count_nonzero(self.overlapping)),
            overlap_area=float(self.surface_area[self.overlapping].sum() / self.surface_area.sum())
            if self.surface_area.sum() > 0 else 0.0,
            usage=self.usage,
        )


def measure(positions, corner_vert, face_start, corner_uv, overlap_resolution: int = OVERLAP_RESOLUTION,
            cancel=None, mesh_edges=None, triangles=None) -> Distortion:
    """Measure the layout ``corner_uv : (c, 2)`` of a polygon mesh (``positions (n, 3)``, ``corner_vert
    (c,)``, ``face_start (f,)``).

    Overlaps are found exactly (:func:`overlap.faces`), deeper than a thousandth of a texel at
    ``overlap_resolution`` texels across the layout's bounding square (0: not looked for). A face is
    collapsed when its UVs have less than a millionth of the area its surface deserves. Faces of zero
    surface area are ignored (they show no texture), and so are a face's triangles that hold less than a
    millionth of its surface (slivers). ``cancel()`` may return True to stop the overlap
    search (:class:`InterruptedError`); ``mesh_edges``: the mesh's :class:`meshdata.Edges` and
    ``triangles``: its :func:`meshdata.polygon_triangles`, when the caller has them. ``returns``
    :class:`Distortion`.
    """
    positions = np.asarray(positions, dtype=np.float64)
    corner_vert = np.asarray(corner_vert)
    face_start = np.asarray(face_start)
    corner_uv = np.asarray(corner_uv, dtype=np.float64)
    if triangles is None:
        triangles = meshdata.polygon_triangles(meshdata.corner_coordinates(positions, corner_vert), face_start)
    sizes = meshdata.face_sizes(face_start, corner_vert.shape[0]).astype(np.int64)
    big, small, signed, surface = (np.empty(triangles.shape[0]) for _ in range(4))
    for first in range(0, triangles.shape[0], TRIANGLE_CHUNK):  # in cache-sized chunks
        part = slice(first, first + TRIANGLE_CHUNK)
        chosen = triangles[part]
        big[part], small[part], signed[part], surface[part] = triangle_jacobians(positions[corner_vert[chosen]],
                                                                                 corner_uv[chosen])
    n_faces = face_start.shape[0]
    uv_total = np.abs(signed).sum()
    surface_total = surface.sum()
    scale = float(np.sqrt(uv_total / surface_total)) if surface_total > 0 and uv_total > 0 else 1.0
    # Per face from its triangles, which are consecutive: reduceat over each face's first triangle
    # (every face has one), or the triangles themselves when every face is a triangle.
    first_triangle = np.cumsum(sizes - 2) - (sizes - 2)

    def per_face(reduce, values):
        return values if values.shape[0] == n_faces else reduce.reduceat(values, first_triangle)

    face_surface = per_face(np.add, surface)
    # A triangle shows its face's texture when it holds more than DEGENERATE_SHARE of the face's surface:
    # a sliver along three corners all but in a row shows none, and its UVs, in single precision as a
    # UV map keeps them, cannot even hold the sign of its area.
    shown_tri = surface > DEGENERATE_SHARE * (face_surface if surface.shape[0] == n_faces else
                                              np.repeat(face_surface, sizes - 2))
    # Each triangle's fair share of the texture: its surface area at the layout's overall scale.
    tiny = DEGENERATE_SHARE * surface * (uv_total / surface_total if surface_total > 0 else 0.0)
    degenerate_tri = (np.abs(signed) <= tiny) & shown_tri
    big_n = np.where(degenerate_tri, np.inf, big * scale)
    small_n = np.where(degenerate_tri, 0.0, small * scale)
    face_uv = per_face(np.add, signed)
    stretch_max = per_face(np.maximum, np.where(shown_tri, big_n, 0.0))
    stretch_min = per_face(np.minimum, np.where(shown_tri, small_n, np.inf))
    finite = np.isfinite(big_n) & np.isfinite(small_n)
    l2_tri = np.sqrt(np.where(finite, (big_n ** 2 + small_n ** 2) / 2, 0.0))
    l2_sum = per_face(np.add, surface * l2_tri ** 2)
    l2 = np.sqrt(np.divide(l2_sum, face_surface, out=np.zeros(n_faces), where=face_surface > 0))
    ratio = np.ones_like(big_n)
    np.divide(big_n, small_n, out=ratio, where=finite & (small_n > 0) & shown_tri)
    angle = np.maximum(per_face(np.maximum, ratio), 1.0)
    area_ratio = np.divide(face_surface, np.abs(face_uv) * scale ** -2, out=np.ones(n_faces),
                           where=np.abs(face_uv) > 0)
    degenerate = per_face(np.logical_or, degenerate_tri)
    flipped_tri = (signed < -tiny) & shown_tri
    flipped = per_face(np.logical_or, flipped_tri)
    shown = face_surface > 0
    stretch_min[~np.isfinite(stretch_min)] = 0.0
    measured = Distortion(face_surface, face_uv, stretch_max, stretch_min, l2, angle, area_ratio,
                          flipped & shown & ~degenerate, degenerate & shown, np.zeros(n_faces, dtype=bool), scale,
                          _usage(corner_uv, uv_total), triangles)
    if overlap_resolution:
        measured.overlapping = overlapping_faces(measured, corner_uv, corner_vert, face_start, mesh_edges,
                                                 overlap_resolution, cancel=cancel)
    return measured


def overlapping_faces(measured: Distortion, corner_uv, corner_vert, face_start, mesh_edges=None,
                      resolution: int = OVERLAP_RESOLUTION, any_only=False, cancel=None) -> np.ndarray:
    """The shown faces of the measured layout ``corner_uv`` that lie over another (:func:`overlap.layout_faces`;
    with ``any_only`` the search may stop at the first): ``returns (f,) bool``. The proof that needs every
    face to keep its winding is used when none is flipped or collapsed."""
    one_way = not (measured.flipped.any() or measured.degenerate.any())
    found = overlap.layout_faces(corner_uv, corner_vert, face_start, mesh_edges, resolution, one_way,
                                 any_only=any_only, cancel=cancel, triangles=measured.triangles)
    return found & (measured.surface_area > 0)


def _usage(corner_uv, uv_total) -> float:
    """The share of the layout's bounding square that its faces cover (overlaps counted twice)."""
    columns = [corner_uv[:, k] for k in range(2)]
    with np.errstate(invalid="ignore"):
        spans = [float(np.nanmax(c) - np.nanmin(c)) if np.isfinite(c).any() else 0.0 for c in columns]
    side = max(spans)
    return float(uv_total / side ** 2) if side > 0 and np.isfinite(side) else 0.0


def seam_edges(corner_vert, face_start, corner_uv, tolerance: float = 1e-6,
               mesh_edges=None) -> tuple[meshdata.Edges, np.ndarray]:
    """Manifold edges whose two sides carry different UVs at both ends (the layout's seams).

    Sides that differ by one whole-number shift (a face moved across the seam of a cylindrical or
    spherical mapping, read through REPEAT) are continuous, and so is an edge that differs at one end
    only (a pole, or the tip of a cut). ``tolerance`` is in UV units; ``mesh_edges``: the mesh's
    :class:`meshdata.Edges` when the caller has them. ``returns (edges, seam (e,) bool)``.
    """
    corner_vert = np.asarray(corner_vert, dtype=np.int64)
    corner_uv = np.asarray(corner_uv, dtype=np.float64)
    if mesh_edges is None:
        mesh_edges = meshdata.edges(corner_vert, face_start)
    seam = np.zeros(mesh_edges.vertices.shape[0], dtype=bool)
    manifold = np.flatnonzero(mesh_edges.faces == 2)
    if manifold.size == 0:
        return mesh_edges, seam
    one, two = (corners[manifold] for corners in mesh_edges.side_corners())
    following = mesh_edges.next_corner
    same_start = corner_vert[one] == corner_vert[two]
    two_a = np.where(same_start, two, following[two])
    two_b = np.where(same_start, following[two], two)
    one_next = following[one]
    # Column by column (u, then v): per-row work on (k, 2) arrays costs several times more.
    equal_start = equal_end = whole = True
    for column in (np.ascontiguousarray(corner_uv[:, 0]), np.ascontiguousarray(corner_uv[:, 1])):
        start = column[one] - column[two_a]
        end = column[one_next] - column[two_b]
        equal_start = equal_start & (np.abs(start) <= tolerance)
        equal_end = equal_end & (np.abs(end) <= tolerance)
        whole = whole & (np.abs(start - np.round(start)) <= tolerance) & (np.abs(end - start) <= tolerance)
    # Different at both ends (in u or in v), and not one whole-number shift.
    seam[manifold] = ~equal_start & ~equal_end & ~whole
    return mesh_edges, seam


def seam_length(positions, corner_vert, face_start, corner_uv, mesh_edges=None) -> float:
    """Total surface length of the layout's seams (see :func:`seam_edges`)."""
    mesh_edges, seam = seam_edges(corner_vert, face_start, corner_uv, mesh_edges=mesh_edges)
    ends = np.asarray(positions, dtype=np.float64)[mesh_edges.vertices[seam]]
    if not ends.size:
        return 0.0
    step = ends[:, 1] - ends[:, 0]
    return float(np.sqrt(np.einsum("ij,ij->i", step, step)).sum())


METRICS = ("STRETCH", "ANGLE", "AREA")
# The colour ramp of :func:`face_colours`: no distortion, a quarter more, twice or more (linear RGB).
_RAMP_COLOURS = np.array([[0.05, 0.2, 1.0], [0.1, 0.9, 0.2], [1.0, 0.05, 0.02]])
FLIPPED_COLOUR = (1.0, 0.0, 1.0, 1.0)
COLLAPSED_COLOUR = (0.0, 0.0, 0.0, 1.0)
OVERLAP_COLOUR = (1.0, 0.85, 0.0, 1.0)


def face_colours(measured: Distortion, metric: str = "STRETCH") -> np.ndarray:
    """A colour per face showing where the layout distorts: ``returns (f, 4) float32`` linear RGBA.

    ``metric``: 'STRETCH' (the larger of G and 1/g, normalised), 'ANGLE' (G / g) or 'AREA' (G g or its
    inverse). Blue at 1, green at 1.25, red at 2 and beyond (log scale between); flipped faces magenta,
    collapsed black, overlapping yellow.
    """
    if metric == "STRETCH":
        value = np.maximum(measured.stretch_max, 1 / np.maximum(measured.stretch_min, 1e-300))
    elif metric == "ANGLE":
        value = measured.angle
    elif metric == "AREA":
        value = np.maximum(measured.area_ratio, 1 / np.maximum(measured.area_ratio, 1e-300))
    else:
        raise OptionError(f"The metric must be one of {METRICS}, not {metric!r}")
    position = np.clip(np.log2(np.where(np.isfinite(value), np.maximum(value, 1.0), 2.0)), 0.0, 1.0)
    stops = np.array([0.0, np.log2(1.25), 1.0])
    colours = np.ones((value.shape[0], 4), dtype=np.float32)
    for channel in range(3):
        colours[:, channel] = np.interp(position, stops, _RAMP_COLOURS[:, channel])
    colours[measured.overlapping] = OVERLAP_COLOUR
    colours[measured.flipped] = FLIPPED_COLOUR
    colours[measured.degenerate] = COLLAPSED_COLOUR
    return colours
