# SPDX-License-Identifier: GPL-3.0-or-later
"""AUTO: try every mapping that fits the shape, measure each, keep the best clean one, and say why.

Candidates: the analytic mappings (planar along the thinnest axis, cylindrical, spherical, cube), the
isometric unfolding where the mesh unrolls (flat, or flat but for cone points), the Fast atlas
(Textury's projection charts: a clean layout in a fraction of a second, so there is always one to fall
back on), and xatlas when the Atlas preset is Balanced or Quality and the time budget leaves room.

A layout is **clean** when no face is flipped, collapsed or lying over another (judged exactly, deeper
than a thousandth of a texel at the check resolution: the bake's, or 2048 texels if that is finer). A
clean layout always wins over one that is not; among clean layouts the lowest

    score = L2 stretch * (1 + SEAM_WEIGHT * seam length / sqrt(surface area))

wins: distortion first, then a preference for one continuous chart (a globe keeps its single seam rather
than six cube cells of slightly lower stretch). Layouts are checked for overlaps in the order of their
scores, so a layout that cannot win is never searched through. Only when no layout is clean does the
least bad one win, by the same score times ``1 + OVERLAP_WEIGHT * share of faces overlapping or collapsed``
(flipped layouts never). The budget bounds the time spent: a candidate that would start past it is not
tried, but the Fast atlas always runs unless a clean layout is already in hand, so time running out can
never turn a clean answer into an overlapping one.
"""

import time
from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import OptionError, TexturyError
from ..meshdata import MeshArrays, column_bounds, validate
from . import developability, distortion, mapping

__all__ = ["label", "Candidate", "Choice", "seam_ratio", "best", "evaluate", "choose", "DEFAULT_BUDGET"]

SEAM_WEIGHT = 0.05
OVERLAP_WEIGHT = 10.0
# The candidates in the order they are tried; FAST and XATLAS are the Atlas mapping with its presets.
CANDIDATES = ("PLANAR", "CYLINDRICAL", "SPHERICAL", "CUBE", "UNFOLD", "FAST", "XATLAS")
# Equal scores go to the earlier candidate: the documented formulas first, then the unfolding, then the atlases.
PREFERENCE = CANDIDATES
LABELS = {"FAST": "atlas (fast)", "XATLAS": "atlas (xatlas)"}
DEFAULT_BUDGET = 20.0
# xatlas is not started when the budget left is below this estimate of its time (seconds per triangle);
# nor is the Fast atlas (seconds per face, about twice what it takes here) when a clean layout is in hand.
XATLAS_SECONDS_PER_TRIANGLE = 4e-5
FAST_SECONDS_PER_FACE = 1e-5


def label(name: str, preset: str = "BALANCED") -> str:
    """How a candidate is named in reports: 'cube', 'atlas (fast)', 'atlas (balanced)'..."""
    if name == "XATLAS":
        return f"atlas ({preset.lower()})"
    return LABELS.get(name, name.lower())


@dataclass
class Candidate:
    """One mapping tried: its summary (None when it could not run), score, seam length ratio (weighed only
    when it is not flipped), time, a note
    (why it was left out, or what it did), and whether its overlaps were searched (``checked``) and
    counted in full (``counted``)."""

    mapping: str
    summary: distortion.Summary | None = None
    score: float = float("inf")
    seam_ratio: float = 0.0
    seconds: float = 0.0
    note: str = ""
    name: str = ""
    checked: bool = False
    counted: bool = False
    uv: np.ndarray | None = field(default=None, repr=False)
    report: mapping.MappingReport | None = field(default=None, repr=False)
    measured: distortion.Distortion | None = field(default=None, repr=False)

    @property
    def eligible(self) -> bool:
        """Measured, not flipped, with a finite score."""
        return self.summary is not None and not self.summary.flipped and np.isfinite(self.score)

    @property
    def clean(self) -> bool:
        """Checked, and no face flipped, collapsed or overlapping."""
        return self.eligible and self.checked and self.summary.clean

    def line(self) -> str:
        title = self.name or self.mapping.lower()
        if self.summary is None:
            return f"{title}: {self.note}"
        verdict = f"score {self.score:.3f}" if self.eligible else "left out (flipped faces)"
        if self.eligible and not self.checked:
            verdict += ", overlaps not searched (a clean layout scored better)"
        elif self.summary.overlapping and not self.counted:
            verdict += ", overlapping faces (not counted)"
        described = self.summary.describe()
        if self.checked and self.summary.overlapping and not self.counted:
            described = described.replace(f"{self.summary.overlapping} overlapping", "some overlapping")
        seams = f"; seams {self.seam_ratio:.2f}" if self.eligible else ""
        text = f"{title}: {verdict}; {described}{seams}"
        return text + (f"; {self.note}" if self.note else "")


@dataclass
class Choice:
    """The chosen mapping (one of :data:`mapping.MAPPINGS`) with its UVs, every candidate, the developability
    report, the reason and the winning candidate."""

    mapping: str
    corner_uv: np.ndarray
    report: mapping.MappingReport
    candidates: list
    developability: developability.Report
    reason: str
    chosen: Candidate | None = None


def _thinnest_axis(mesh: MeshArrays) -> str:
    low, high = column_bounds(mesh.positions[mesh.corner_vert])
    extent = high - low
    return "XYZ"[int(np.argmin(extent))]


def seam_ratio(mesh: MeshArrays, uv, measured: distortion.Distortion, mesh_edges=None) -> float:
    """The layout's seam length over the square root of the surface area (scale-free)."""
    root = float(np.sqrt(measured.surface_area.sum())) or 1.0
    return distortion.seam_length(mesh.positions, mesh.corner_vert, mesh.face_start, uv, mesh_edges) / root


def _score(candidate: Candidate, with_overlaps: bool) -> float:
    summary = candidate.summary
    score = summary.l2 * (1 + SEAM_WEIGHT * candidate.seam_ratio)
    if with_overlaps:
        score *= 1 + OVERLAP_WEIGHT * (summary.overlapping + summary.degenerate) / max(summary.faces, 1)
    return score


def _rank(candidate, with_overlaps=False):
    """Lower ranks win: the score (equal to six digits is equal), then :data:`PREFERENCE`."""
    score = _score(candidate, True) if with_overlaps else candidate.score
    return round(score, 6), PREFERENCE.index(candidate.mapping)


def best(candidates):
    """The winner among measured candidates: the clean one with the lowest score (ties: see
    :data:`PREFERENCE`), else (nothing clean) the eligible one with the lowest score counting its overlaps;
    None when every one is flipped."""
    clean = [c for c in candidates if c.clean]
    if clean:
        return min(clean, key=_rank)
    eligible = [c for c in candidates if c.eligible and c.checked]
    if not eligible:
        return None
    return min(eligible, key=lambda c: _rank(c, True))


class _Clock:
    def __init__(self, budget):
        self.start, self.budget = time.monotonic(), budget

    def left(self) -> float:
        return self.budget - (time.monotonic() - self.start)


def evaluate(mesh: MeshArrays, options: mapping.MappingOptions, seams=None, budget: float = DEFAULT_BUDGET,
             progress=None, include=CANDIDATES, surface=None, resolution: int = distortion.OVERLAP_RESOLUTION,
             count_overlaps: bool = False) -> tuple[list, developability.Report]:
    """Map and measure every candidate: ``returns (candidates, developability report)``.

    ``options`` supplies the window, tiles and repairs shared by all, and the Atlas preset (xatlas is a
    candidate only when it is Balanced or Quality); ``budget`` seconds bound the optional candidates;
    ``resolution`` sets the overlap check's tolerance (see :mod:`.distortion`); ``progress(fraction)`` may
    return False to cancel (:class:`InterruptedError`); ``surface``: the mesh's developability report when
    the caller has it. Overlaps are searched in score order until a clean layout is found (those that
    cannot win are not searched); with ``count_overlaps`` every candidate's overlapping faces are counted.
    """
    if not (np.isfinite(budget) and budget > 0):
        raise OptionError(f"The time budget must be a positive number of seconds, not {budget}")
    clock = _Clock(budget)
    validate(mesh)
    mesh_edges = mesh.mesh_edges()  # once, for every candidate's seams
    if surface is None:
        surface = developability.analyse(mesh.positions, mesh.corner_vert, mesh.face_start,
                                         seams if options.respect_seams else None, mesh_edges=mesh_edges)
    names = [n for n in include if n != "XATLAS" or options.unwrap_preset != "FAST"]
    steps = len(names) + 1

    def report(step):
        if progress is not None and progress(step / steps) is False:
            raise InterruptedError("AUTO was cancelled")

    candidates = []

    def search():
        """Overlaps in score order, until a clean layout is found: nothing after it can win."""
        for candidate in sorted((c for c in candidates if c.eligible), key=_rank):
            if not candidate.checked:
                if any(c.clean and _rank(c) < _rank(candidate) for c in candidates) and not count_overlaps:
                    continue
                _check(candidate, mesh, resolution, count_overlaps)
            if candidate.clean and not count_overlaps:
                return

    spent = []  # seconds each candidate took, mapped and measured: what the next one will take, about
    for index, name in enumerate(names):
        report(index)
        candidate = Candidate(name, name=label(name, options.unwrap_preset))
        candidates.append(candidate)
        if spent and name not in ("FAST", "XATLAS"):
            # One more candidate, and the overlap check at the end (about half a candidate), must fit.
            needed = 1.5 * float(np.median(spent))
            if needed > clock.left():
                candidate.note = f"not tried: it would need about {needed:.1f} s, past the time budget"
                continue
        began = time.monotonic()
        if name == "FAST":
            # The fallback: it runs unless a clean layout is in hand and it would not fit in the budget.
            estimate = FAST_SECONDS_PER_FACE * mesh.n_faces
            if estimate > clock.left():
                search()
                if any(c.clean for c in candidates):
                    candidate.note = (f"not tried: it would need about {estimate:.0f} s and a clean layout was "
                                      "found already")
                    continue
        if not _try(candidate, mesh, options, seams, surface, clock, progress, index, steps):
            continue
        candidate.measured = distortion.measure(mesh.positions, mesh.corner_vert, mesh.face_start, candidate.uv,
                                                overlap_resolution=0, mesh_edges=mesh_edges, triangles=mesh.triangles())
        candidate.summary = candidate.measured.summary()
        if not candidate.summary.flipped:  # a flipped layout cannot win: its seams are never weighed
            candidate.seam_ratio = seam_ratio(mesh, candidate.uv, candidate.measured, mesh_edges)
            candidate.score = _score(candidate, False)
        if name == "FAST":  # checked at once (its own check): whatever the budget, a clean answer stays
            _check(candidate, mesh, resolution, count_overlaps)
        elif name != "XATLAS":
            spent.append(time.monotonic() - began)
    report(len(names))
    search()
    if not any(c.clean for c in candidates):  # nothing clean: the least bad one needs its overlaps counted
        for candidate in candidates:
            if candidate.eligible and not candidate.counted:
                _check(candidate, mesh, resolution, True)
    return candidates, surface


def _try(candidate, mesh, options, seams, surface, clock, progress, index, steps) -> bool:
    """Map one candidate into ``candidate.uv``; ``returns`` whether it ran (else the note says why)."""
    name = candidate.mapping
    left = clock.left()
    if name != "FAST" and left <= 0:
        candidate.note = "not tried: the time budget was spent"
        return False
    if name == "UNFOLD" and not surface.unrolls:
        candidate.note = f"not tried: the surface is {surface.describe()}"
        return False
    if name == "XATLAS":
        triangles = mesh.n_corners - 2 * mesh.n_faces
        if triangles * XATLAS_SECONDS_PER_TRIANGLE > left:
            candidate.note = (f"not tried: xatlas would need about {triangles * XATLAS_SECONDS_PER_TRIANGLE:.0f} s "
                              f"and {max(left, 0):.0f} s of the budget were left")
            return False
    chosen = replace(options, mapping=name, auto=False)
    if name in ("FAST", "XATLAS"):
        chosen = replace(chosen, mapping="ATLAS", unwrap_preset="FAST" if name == "FAST" else options.unwrap_preset)
    elif name == "PLANAR":
        chosen = replace(chosen, axis=_thinnest_axis(mesh))
        candidate.note = f"along {chosen.axis}"
    elif name in ("CYLINDRICAL", "SPHERICAL"):
        # The documented u runs clockwise (mirrored from outside); AUTO wants a readable texture.
        chosen = replace(chosen, mirror_u=True)
        candidate.note = "u mirrored to read from outside"
    sub_progress = None
    if progress is not None:
        def sub_progress(fraction):
            return progress((index + fraction) / steps)
    began = time.monotonic()
    try:
        candidate.uv, candidate.report = mapping.map_mesh(mesh, chosen, seams=seams, progress=sub_progress,
                                                          timeout=max(left, 1.0) if name == "XATLAS" else None,
                                                          verify=False)
    except TimeoutError as error:
        candidate.note = f"stopped: {error}, past the time budget"
        return False
    except TexturyError as error:
        candidate.note = f"failed: {error}"
        return False
    candidate.seconds = time.monotonic() - began
    return True


def _check(candidate, mesh, resolution, count) -> None:
    """Search the candidate's layout for overlaps (all of them with ``count``, else up to the first)."""
    measured = candidate.measured
    if candidate.report is not None and candidate.report.overlapping == 0:  # its own exact check found none
        candidate.checked = candidate.counted = True
        return
    found = distortion.overlapping_faces(measured, candidate.uv, mesh.corner_vert, mesh.face_start,
                                         mesh.mesh_edges(), resolution, any_only=not count)
    measured.overlapping = found
    candidate.summary = candidate.measured.summary()
    candidate.checked, candidate.counted = True, count or not found.any()


def choose(mesh: MeshArrays, options: mapping.MappingOptions, seams=None, budget: float = DEFAULT_BUDGET,
           progress=None, include=CANDIDATES, resolution: int = distortion.OVERLAP_RESOLUTION) -> Choice:
    """The AUTO mapping: see the module docstring. Raises :class:`TexturyError` when nothing qualifies."""
    candidates, surface = evaluate(mesh, options, seams, budget, progress, include, resolution=resolution)
    chosen = best(candidates)
    if chosen is None:
        raise TexturyError("AUTO found no mapping without flipped faces: "
                           + "; ".join(c.line() for c in candidates))
    summary = chosen.summary
    if chosen.clean:
        reason = (f"{chosen.name}: the clean layout with the lowest score {chosen.score:.3f} (L2 stretch "
                  f"{summary.l2:.3f}, seams {chosen.seam_ratio:.2f}, no flipped, collapsed or overlapping face, "
                  f"{100 * summary.usage:.0f}% of its square used)")
    else:
        reason = (f"{chosen.name}: no layout was clean; the least bad scores {_score(chosen, True):.3f} (L2 "
                  f"stretch {summary.l2:.3f}, {summary.overlapping} overlapping and {summary.degenerate} collapsed "
                  f"faces, {100 * summary.overlap_area:.1f}% of the surface overlapping)")
    beaten = [c for c in candidates if c.eligible and not c.clean and _rank(c) < _rank(chosen)]
    if beaten:
        reason += "; lower scores but not clean: " + ", ".join(f"{c.name} {c.score:.3f}" for c in beaten[:3])
    left_out = [c.name for c in candidates if c.summary is None or not c.eligible]
    if left_out:
        reason += f"; left out: {', '.join(left_out)}"
    if any("budget" in c.note for c in candidates):
        reason += "; the time budget ran out before every candidate was tried"
    reason += f"; the surface is {surface.describe()}"
    kind = "ATLAS" if chosen.mapping in ("FAST", "XATLAS") else chosen.mapping
    return Choice(kind, chosen.uv, chosen.report, candidates, surface, reason, chosen)
