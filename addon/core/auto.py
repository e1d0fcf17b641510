# SPDX-License-Identifier: GPL-3.0-or-later
"""AUTO: try every mapping that fits the shape, measure each, keep the best, and say why.

Candidates: the analytic mappings (planar along the thinnest axis, cylindrical, spherical, cube), the
isometric unfolding where the mesh unrolls (flat, or flat but for cone points), and xatlas, within a time
budget. A candidate is out when its layout has flipped faces. The others are ranked by

    score = L2 stretch * (1 + SEAM_WEIGHT * seam length / sqrt(surface area))
                       * (1 + OVERLAP_WEIGHT * share of faces that overlap or collapse)

Distortion first; the seam term prefers one continuous chart (one seam down a globe) to many small ones
of slightly lower stretch, as an artist who paints or tiles the texture would; overlaps weigh heavily
(a box projection folding the monkey's ears onto its head loses to an atlas).
"""

import time
from dataclasses import dataclass, field, replace

import numpy as np

from . import developability, distortion, mapping
from .errors import TexturyError
from .meshdata import MeshArrays, validate

SEAM_WEIGHT = 0.05
OVERLAP_WEIGHT = 10.0
CANDIDATES = ("PLANAR", "CYLINDRICAL", "SPHERICAL", "CUBE", "UNFOLD", "XATLAS")
DEFAULT_BUDGET = 20.0
# xatlas is not started when the budget left is below this estimate of its time (seconds per triangle).
XATLAS_SECONDS_PER_TRIANGLE = 4e-5


@dataclass
class Candidate:
    """One mapping tried: its summary (None when it could not run), score, seam length ratio, time and a
    note (why it was left out, or what it did)."""

    mapping: str
    summary: distortion.Summary | None = None
    score: float = float("inf")
    seam_ratio: float = 0.0
    seconds: float = 0.0
    note: str = ""
    uv: np.ndarray | None = field(default=None, repr=False)
    report: mapping.MappingReport | None = field(default=None, repr=False)

    @property
    def eligible(self) -> bool:
        return self.summary is not None and not self.summary.flipped and np.isfinite(self.score)

    def line(self) -> str:
        if self.summary is None:
            return f"{self.mapping.lower()}: {self.note}"
        verdict = f"score {self.score:.3f}" if self.eligible else "left out"
        text = f"{self.mapping.lower()}: {verdict}; {self.summary.describe()}; seams {self.seam_ratio:.2f}"
        return text + (f"; {self.note}" if self.note else "")


@dataclass
class Choice:
    """The chosen mapping with its UVs, every candidate, the developability report and the reason."""

    mapping: str
    corner_uv: np.ndarray
    report: mapping.MappingReport
    candidates: list
    developability: developability.Report
    reason: str


def _thinnest_axis(mesh: MeshArrays) -> str:
    extent = np.ptp(mesh.positions[mesh.corner_vert], axis=0)
    return "XYZ"[int(np.argmin(extent))]


def seam_ratio(mesh: MeshArrays, uv, measured: distortion.Distortion, mesh_edges=None) -> float:
    """The layout's seam length over the square root of the surface area (scale-free)."""
    root = float(np.sqrt(measured.surface_area.sum())) or 1.0
    return distortion.seam_length(mesh.positions, mesh.corner_vert, mesh.face_start, uv, mesh_edges) / root


def best(candidates, include=CANDIDATES):
    """The eligible candidate with the lowest score (ties: the earlier in ``include``), or None."""
    eligible = [c for c in candidates if c.eligible]
    return min(eligible, key=lambda c: (c.score, include.index(c.mapping))) if eligible else None


def evaluate(mesh: MeshArrays, options: mapping.MappingOptions, seams=None, budget: float = DEFAULT_BUDGET,
             progress=None, include=CANDIDATES, surface=None) -> tuple[list, developability.Report]:
    """Map and measure every candidate; ``returns (candidates, developability report)``.

    ``options`` supplies the window, tiles and repairs shared by all; ``progress(fraction)`` may return
    False to cancel (:class:`InterruptedError`); ``surface``: the mesh's developability report when the
    caller has it already (computed here otherwise).
    """
    start = time.monotonic()
    validate(mesh)
    mesh_edges = mesh.mesh_edges()  # once, for every candidate's seams
    if surface is None:
        surface = developability.analyse(mesh.positions, mesh.corner_vert, mesh.face_start,
                                         seams if options.respect_seams else None, mesh_edges=mesh_edges)
    candidates = []
    for index, name in enumerate(include):
        if progress is not None and progress(index / len(include)) is False:
            raise InterruptedError("AUTO was cancelled")
        candidate = Candidate(name)
        candidates.append(candidate)
        left = budget - (time.monotonic() - start)
        if name == "UNFOLD" and not surface.unrolls:
            candidate.note = f"not tried: the surface is {surface.describe()}"
            continue
        if name == "XATLAS" and options.unwrap_preset != "FAST":  # Fast takes a fraction of a second
            triangles = mesh.n_corners - 2 * mesh.n_faces
            if triangles * XATLAS_SECONDS_PER_TRIANGLE > left:
                candidate.note = f"not tried: xatlas would need about {triangles * XATLAS_SECONDS_PER_TRIANGLE:.0f} s"
                continue
        chosen = replace(options, mapping=name)
        if name == "PLANAR":
            chosen = replace(chosen, axis=_thinnest_axis(mesh))
            candidate.note = f"along {chosen.axis}"
        elif name in ("CYLINDRICAL", "SPHERICAL"):
            # The documented u runs clockwise (mirrored from outside); AUTO wants a readable texture.
            chosen = replace(chosen, mirror_u=True)
            candidate.note = "u mirrored to read from outside"
        began = time.monotonic()
        try:
            sub_progress = None
            if progress is not None:
                def sub_progress(fraction, index=index):
                    return progress((index + fraction) / len(include))
            uv, report = mapping.map_mesh(mesh, chosen, seams=seams, progress=sub_progress,
                                          timeout=max(left, 1.0) if name == "XATLAS" else None)
        except TimeoutError as error:
            candidate.note = f"stopped: {error}, past the time budget"
            continue
        except TexturyError as error:
            candidate.note = f"failed: {error}"
            continue
        candidate.seconds = time.monotonic() - began
        candidate.uv, candidate.report = uv, report
        measured = distortion.measure(mesh.positions, mesh.corner_vert, mesh.face_start, uv)
        candidate.summary = measured.summary()
        candidate.seam_ratio = seam_ratio(mesh, uv, measured, mesh_edges)
        if not candidate.summary.flipped:
            overlap = (candidate.summary.overlapping + candidate.summary.degenerate) / max(candidate.summary.faces, 1)
            candidate.score = candidate.summary.l2 * (1 + SEAM_WEIGHT * candidate.seam_ratio) * \
                (1 + OVERLAP_WEIGHT * overlap)
    return candidates, surface


def choose(mesh: MeshArrays, options: mapping.MappingOptions, seams=None, budget: float = DEFAULT_BUDGET,
           progress=None, include=CANDIDATES) -> Choice:
    """The AUTO mapping: see the module docstring. Raises :class:`TexturyError` when nothing qualifies."""
    candidates, surface = evaluate(mesh, options, seams, budget, progress, include)
    chosen = best(candidates, include)
    if chosen is None:
        raise TexturyError("AUTO found no mapping without flipped faces: "
                           + "; ".join(c.line() for c in candidates))
    others = sorted((c for c in candidates if c.eligible and c is not chosen), key=lambda c: c.score)
    reason = (f"{chosen.mapping.lower()}: lowest score {chosen.score:.3f} (L2 stretch {chosen.summary.l2:.3f}, "
              f"seams {chosen.seam_ratio:.2f})")
    if others:
        reason += "; then " + ", ".join(f"{c.mapping.lower()} {c.score:.3f}" for c in others[:3])
    left_out = [c.mapping.lower() for c in candidates if not c.eligible]
    if left_out:
        reason += f"; left out: {', '.join(left_out)}"
    reason += f"; the surface is {surface.describe()}"
    return Choice(chosen.mapping, chosen.uv, chosen.report, candidates, surface, reason)
