# SPDX-License-Identifier: GPL-3.0-or-later
"""Packing charts by their outlines, so that each settles into the gaps the ones before it left.

A chart's box wastes what its outline leaves empty (a disc fills 79 % of it, a crescent far less); boxes
packed on shelves keep all of that waste. Here the square is a strip of columns, each a cell wide, with a
skyline: the height up to which each column is taken. Each chart is described, in each of its four
quarter turns, by two profiles over the columns it spans: the lowest and the highest point of its
outline in each column (found exactly from its border segments: at their ends and where they cross a
column line). A chart put down with its left column at x rises until no column of its lower profile is
below the skyline; of every x and turn, the one whose top ends lowest wins (ties: the leftmost), or in
a second packing the one whose top plus the area it leaves empty beneath is least. Its upper profile,
widened on each side by the columns a gap spans and raised by the gap, becomes the skyline there, so
any two charts end at least a gap apart, up and down and sideways. Charts go largest first (or, in the
second packing, longest short side first); the strip's width is tried a few times, and the squarest
result wins.

Turns are quarter turns, never mirrors, so every face keeps its winding. Charts fill the gaps between the
charts below them; a skyline cannot reach the caves under an overhang (an arch, a truck's wheel arches,
the hollow side of a crescent), so as each chart goes down, the largest box between its underside and
the skyline is kept, a gap from everything, and a later chart whose box fits one goes there instead of
onto the skyline (the box left over is cut in two, a guillotine cut). Nor can it reach a chart's
pockets (a ring's hole, a window frame's opening, a C's slot where the columns close over it), which the
profiles take as solid: their free boxes, found from the chart's own border, are kept the same way once
the chart is down. All this keeps the packing a loop over charts rather than over texels. The smallest
charts (specks a few cells across, hundreds on a scan) are first put on shelves in bundles, and each
bundle is nested as one box.
"""

import math
from dataclasses import dataclass

import numpy as np
from numpy.lib.stride_tricks import as_strided

__all__ = ["Placement", "bundled", "shelves", "bundles", "quarter_turn", "turned", "profiles", "Outlines", "outlines",
           "nest", "COLUMNS"]

# Charts no larger than BUNDLED_CELLS cells either way go on shelves into bundles BUNDLE_CELLS cells
# wide and about as tall, each nested as a box (placing a speck costs as much as placing a large chart).
BUNDLED_CELLS = 3
BUNDLE_CELLS = 24
# At most MAX_NESTED charts are nested one by one (each costs tens of microseconds per strip): past that
# the smallest go into bundles too, and bundles grow so that there are about MAX_BUNDLES of them.
MAX_NESTED = 1500
MAX_BUNDLES = 100
# Columns across the square (fewer when the gap is wider than a 512th of the side: a cell is never
# narrower than the gap, since half-gap cells cost twice the time for a percent more of the square).
COLUMNS = 512
# Strip widths tried per packing: the first from the charts' box area at EXPECTED_DENSITY (the second
# packing: where the first one's best strip points), the next from the area the one before took; a
# strip that rises above the best square so far stops at once.
WIDTH_TRIES = 2
EXPECTED_DENSITY = 1.0
# A chart spanning m columns is tried at every place at once when m times the columns is at most
# FULL_SEARCH; a wider one at every max(STRIDE, m // STRIDE_SHARE)-th place first, then round the best.
FULL_SEARCH = 4096
STRIDE = 4
STRIDE_SHARE = 4
# Charts spanning up to ACROSS_COLUMNS columns reduce their (columns, turns, places) differences over the
# columns as the outermost axis (a few contiguous maxima); wider ones over the middle axis.
ACROSS_COLUMNS = 64
# Boxes of free space under the charts (caves the skyline cannot reach) take the charts that fit them
# (CAVES False leaves them empty: for comparisons). A cave is kept when both its sides are at least the
# CAVE_QUANTILE quantile of the charts' shorter sides.
CAVES = True
CAVE_QUANTILE = 0.1
# Boxes kept per cave: round its deepest place, then round the deepest places beside the ones before.
CAVE_BOXES = 8
# When the first box of a cave (round its deepest place) is less tall than CAVE_TALL of the cave's depth
# there (its floor or roof uneven), it is found again as the box of most area round that place.
CAVE_TALL = 0.6
# Boxes kept per chart and turn in the pockets of its outline (holes, and hollows its columns close over).
POCKET_BOXES = 4
# The weight of the area a chart leaves empty under it, in the second packing tried (see _strip).
SNUG = 1.0
# ... for charts at least SNUG_COLUMNS columns wide (narrower ones leave little under them).
SNUG_COLUMNS = 16


@dataclass
class Placement:
    """Where each chart went: ``x, y (k,) float64`` its lower left corner after ``turn (k,) int64``
    quarter turns (counter-clockwise) about its own box; ``side``: the square's side holding them all,
    with half a gap round the border; in the charts' units."""

    x: np.ndarray
    y: np.ndarray
    turn: np.ndarray
    side: float


def bundled(size, cell, gap) -> tuple[np.ndarray, float]:
    """Which charts of ``size (k, 2)`` go into bundles (specks of at most :data:`BUNDLED_CELLS` cells,
    and the smallest beyond the :data:`MAX_NESTED` largest), and the bundles' width: ``returns (bundled
    (k,) bool, width)``."""
    longest = size.max(axis=1) if size.size else np.zeros(0)
    small = longest <= BUNDLED_CELLS * cell
    if np.count_nonzero(~small) > MAX_NESTED:
        small |= longest < np.sort(longest)[-MAX_NESTED]
    if not small.any():
        return small, BUNDLE_CELLS * cell
    boxes = float(np.sum((size[small, 0] + gap) * (size[small, 1] + gap)))
    across = max(BUNDLE_CELLS * cell, 2 * float(longest[small].max()) + gap, math.sqrt(boxes / MAX_BUNDLES))
    return small, across


def shelves(size, gap, across) -> tuple[np.ndarray, np.ndarray]:
    """Boxes ``size (k, 2)`` on next-fit shelves ``across`` wide (a box wider than that has a shelf of its
    own), tallest first, each ``gap`` from the next: ``returns (x (k,), y (k,))``, each box's lower left
    corner."""
    count = size.shape[0]
    width, height = size[:, 0] + gap, size[:, 1] + gap
    order = np.lexsort((-width, -height))
    cumulative = np.concatenate([[0.0], np.cumsum(width[order])])
    x, y = np.empty(count), np.empty(count)
    first, top = 0, 0.0
    while first < count:  # one pass per shelf
        last = max(int(np.searchsorted(cumulative, cumulative[first] + across, side="right")) - 1, first + 1)
        boxes = order[first:last]
        x[boxes] = cumulative[first:last] - cumulative[first]
        y[boxes] = top
        top += float(height[order[first]])
        first = last
    return x, y


def bundles(size, gap, across) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Boxes ``size (k, 2)`` on next-fit shelves (:func:`shelves`), in bundles about ``across`` wide and
    tall: ``returns (bundle (k,) of each box, its offset in it (k, 2), each bundle's size (b, 2))``."""
    if not size.shape[0]:
        return np.zeros(0, dtype=np.int64), np.zeros((0, 2)), np.zeros((0, 2))
    x, y = shelves(size, gap, across)
    # A shelf belongs to the bundle its floor is in; each bundle starts at its lowest shelf.
    bundle = np.unique((y / across).astype(np.int64), return_inverse=True)[1].reshape(-1)
    n_bundle = int(bundle.max()) + 1
    floor = np.full(n_bundle, np.inf)
    np.minimum.at(floor, bundle, y)
    offset = np.stack([x, y - floor[bundle]], axis=1)
    extent = np.zeros((n_bundle, 2))
    np.maximum.at(extent, bundle, offset + size)
    return bundle, offset, extent


def quarter_turn(turn, width, height):
    """The map of ``turn`` quarter turns counter-clockwise (0 to 3, or an array of them) of boxes
    ``width, height``, moved back into the turned box's positive quadrant: ``returns (cos, sin, shift_x,
    shift_y)``, so a point goes to ``(cos x - sin y + shift_x, sin x + cos y + shift_y)``."""
    turn = np.asarray(turn)
    cos = np.array([1.0, 0.0, -1.0, 0.0])[turn]
    sin = np.array([0.0, 1.0, 0.0, -1.0])[turn]
    shift_x = np.choose(turn, [0.0, height, width, 0.0])
    shift_y = np.choose(turn, [0.0, 0.0, height, width])
    return cos, sin, shift_x, shift_y


def turned(x, y, width, height, turn):
    """Points ``x, y (s,)`` of charts ``width, height (s,)`` (each point's own chart's box) after
    ``turn`` quarter turns (see :func:`quarter_turn`): ``returns (x, y)``."""
    cos, sin, shift_x, shift_y = quarter_turn(turn, width, height)
    return cos * x - sin * y + shift_x, sin * x + cos * y + shift_y


def profiles(chart, x0, y0, x1, y1, width, cell) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The lowest and highest point in each column of each chart's outline: ``chart (s,)`` the chart of
    each border segment from ``(x0, y0)`` to ``(x1, y1)`` (``(s,)`` each, chart-local: 0 <= x <=
    ``width[chart]``); columns ``cell`` wide. ``returns (start (k + 1,) int64, low (n,), high (n,))``:
    chart k's columns are ``low[start[k]:start[k + 1]]``. A column's extremes lie on the outline at a
    segment's end inside it or where a segment crosses its side, so both are exact."""
    columns = (np.asarray(width) / cell).astype(np.int64) + 1
    start = np.concatenate([[0], np.cumsum(columns)])
    low = np.full(int(start[-1]), np.inf)
    high = np.full(int(start[-1]), -np.inf)
    last = columns[chart] - 1
    base = start[chart]
    for x, y in ((x0, y0), (x1, y1)):
        where = base + np.clip((x / cell).astype(np.int64), 0, last)
        np.minimum.at(low, where, y)
        np.maximum.at(high, where, y)
    left, right = np.minimum(x0, x1), np.maximum(x0, x1)
    first_line = np.floor(left / cell).astype(np.int64) + 1
    count = np.maximum(np.floor(right / cell).astype(np.int64) - first_line + 1, 0)
    if count.any():
        segment = np.repeat(np.arange(chart.shape[0]), count)
        line = np.repeat(first_line, count) + np.arange(segment.shape[0]) - np.repeat(np.cumsum(count) - count, count)
        ax, ay, bx, by = x0[segment], y0[segment], x1[segment], y1[segment]
        at = ay + (line * cell - ax) / (bx - ax) * (by - ay)  # count > 0: the segment is not vertical
        lower, upper = np.minimum(ay, by), np.maximum(ay, by)
        at = np.clip(at, lower, upper)
        seg_base, seg_last = base[segment], last[segment]
        for column in (line - 1, np.minimum(line, seg_last)):
            where = seg_base + np.clip(column, 0, seg_last)
            np.minimum.at(low, where, at)
            np.maximum.at(high, where, at)
    # A column the outline never reached (only where rounding put a line on a chart's very edge) takes
    # its neighbours' extremes.
    empty = np.flatnonzero(~np.isfinite(low))
    if empty.size:
        owner = np.searchsorted(start, empty, side="right") - 1
        for where, k in zip(empty.tolist(), owner.tolist(), strict=True):
            s, e = int(start[k]), int(start[k + 1])
            finite = np.isfinite(low[s:e])
            low[where], high[where] = low[s:e][finite].min(initial=0.0), high[s:e][finite].max(initial=0.0)
    return start, low, high


def _column_runs(free) -> tuple[np.ndarray, np.ndarray]:
    """The longest run of free cells in each column of ``free (rows, columns) bool``: ``returns (first
    row, end row) (columns,)`` each, equal where a column has none."""
    rows, n_col = free.shape
    edged = np.zeros((n_col, rows + 2), dtype=np.int8)
    edged[:, 1:-1] = free.T
    edges = edged[:, 1:] - edged[:, :-1]
    column, first = np.nonzero(edges == 1)
    end = np.nonzero(edges == -1)[1]  # runs pair up in order: each column's starts and ends alternate
    best_first, best_end = np.zeros(n_col, dtype=np.int64), np.zeros(n_col, dtype=np.int64)
    if column.size:
        order = np.lexsort((end - first, column))  # per column, its longest run last
        last = order[np.r_[column[order][1:] != column[order][:-1], True]]
        best_first[column[last]], best_end[column[last]] = first[last], end[last]
    return best_first, best_end


def _roomiest(deepest, floor, roof, cell, inset, least) -> tuple[int, int]:
    """Of the runs of columns round column ``deepest``, the one whose box (above the highest ``floor`` and
    below the lowest ``roof`` over the run, ``(m,)`` each; a column no box may cross has an infinite
    floor) has the most area, its width being the run's less ``inset``, both sides at least ``least``:
    ``returns (left, right)`` columns, ``deepest, deepest + 1`` when no run holds such a box. Exact: every
    pair of ends is tried, each side only as far as a box could still be tall enough (the room only
    shrinks outwards)."""
    left_floor = np.maximum.accumulate(floor[deepest::-1])
    left_roof = np.minimum.accumulate(roof[deepest::-1])
    right_floor = np.maximum.accumulate(floor[deepest:])
    right_roof = np.minimum.accumulate(roof[deepest:])
    n_left = max(1, int(np.searchsorted(left_floor - left_roof, -least, side="right")))
    n_right = max(1, int(np.searchsorted(right_floor - right_roof, -least, side="right")))
    rows = (np.minimum(left_roof[:n_left, None], right_roof[None, :n_right])
            - np.maximum(left_floor[:n_left, None], right_floor[None, :n_right]))
    across = (np.arange(n_left)[:, None] + np.arange(1, n_right + 1)) * cell - inset
    area = np.where((rows >= least) & (across >= least), rows * across, -1.0)
    i, j = divmod(int(area.argmax()), n_right)
    return deepest - i, deepest + j + 1


class _Pockets:
    """One chart's pockets: where its columns close over empty space, between a column's lowest and
    highest outline point yet outside the chart (an even number of border crossings to the left). A
    skyline never reaches a pocket, and every other chart stays a gap from the column profiles, so a box
    in one is a gap from everything but this chart; it is kept a gap from this chart's border by blocking
    every cell near it. Each box is the roomiest (:func:`_roomiest`, as a cave's first) round the deepest
    free column left, a gap from the boxes before. The boxes of a turn are found the first time the chart
    is put down in it."""

    def __init__(self, segments, profiles, cell, gap, least):
        self.segments = segments  # per turn, the chart-local border segments (ax, ay, bx, by), closed loops
        self.profiles = profiles  # per turn, the column profiles (low, high)
        self.cell, self.gap, self.least = cell, gap, least
        self.found = [None] * 4

    def boxes(self, turn) -> list:
        """Up to :data:`POCKET_BOXES` boxes ``(x0, y0, x1, y1)`` in the pockets of the chart in ``turn``
        (chart-local), a gap apart, both sides at least the least side worth keeping."""
        if self.found[turn] is None:  # a turn whose columns enclose too little has none
            self.found[turn] = self._find(*self.segments[turn], *self.profiles[turn]) if self.segments[turn] else []
        return self.found[turn]

    def _find(self, ax, ay, bx, by, low, high) -> list:
        cell, gap = self.cell, self.gap
        n_col = low.shape[0]
        n_row = int(float(high.max()) / cell) + 1
        # Outside the chart: an even number of crossings along the row through each cell's centre, leftwards.
        y_lo, y_hi = np.minimum(ay, by), np.maximum(ay, by)
        first_row = np.ceil(y_lo / cell - 0.5).astype(np.int64)
        count = np.maximum(np.ceil(y_hi / cell - 0.5).astype(np.int64) - first_row, 0)
        segment = np.repeat(np.arange(ax.shape[0]), count)
        row = np.repeat(first_row, count) + np.arange(segment.shape[0]) - np.repeat(np.cumsum(count) - count, count)
        sx, sy = ax[segment], ay[segment]
        # count > 0: the segment is not horizontal
        at = sx + ((row + 0.5) * cell - sy) / (by[segment] - sy) * (bx[segment] - sx)
        flips = np.zeros((n_row, n_col + 1), dtype=np.uint8)
        np.bitwise_xor.at(flips, (row, np.clip(np.ceil(at / cell - 0.5).astype(np.int64), 0, n_col)), 1)
        free = np.bitwise_xor.accumulate(flips[:, :n_col], axis=1) == 0
        # Between the column's extremes, whole cells.
        bottom = np.arange(n_row)[:, None] * cell
        free &= (bottom >= low) & (bottom + cell <= high)
        if not free.any():
            return []
        # Blocked: every cell within the gap of a cell the border passes through (sampled at half a cell,
        # so a cell it only clips has a sampled neighbour: one cell more).
        samples = np.ceil(np.hypot(bx - ax, by - ay) / (0.5 * cell)).astype(np.int64) + 1
        owner = np.repeat(np.arange(ax.shape[0]), samples)
        t = (np.arange(owner.shape[0]) - np.repeat(np.cumsum(samples) - samples, samples)) / np.repeat(
            np.maximum(samples - 1, 1), samples)
        reach = 1 + int(math.ceil(gap / cell * (1 - 1e-12)))
        near = np.zeros((n_row + 2 * reach, n_col + 2 * reach), dtype=bool)
        near[reach + np.clip(((ay[owner] + t * (by - ay)[owner]) / cell).astype(np.int64), 0, n_row - 1),
             reach + np.clip(((ax[owner] + t * (bx - ax)[owner]) / cell).astype(np.int64), 0, n_col - 1)] = True
        tall = near[reach:reach + n_row].copy()  # widened up and down by reach rows, then sideways
        for shift in range(1, reach + 1):
            tall |= near[reach - shift:reach - shift + n_row]
            tall |= near[reach + shift:reach + shift + n_row]
        blocked = tall[:, reach:reach + n_col].copy()
        for shift in range(1, reach + 1):
            blocked |= tall[:, reach - shift:reach - shift + n_col]
            blocked |= tall[:, reach + shift:reach + shift + n_col]
        free &= ~blocked
        if not free.any():
            return []
        first, end = _column_runs(free)
        floor, roof = first * cell, end * cell  # a column without room has none: no box crosses it
        depth = roof - floor
        boxes = []
        for _ in range(POCKET_BOXES):
            deepest = int(depth.argmax())
            if depth[deepest] < self.least:
                break
            left, right = _roomiest(deepest, floor, roof, cell, 0.0, self.least)
            lo, hi = float(floor[left:right].max()), float(roof[left:right].min())
            if (right - left) * cell >= self.least and hi - lo >= self.least:
                boxes.append((left * cell, lo, right * cell, hi))
            # The next box a gap away: the columns this one spans, and the gap's beside them, are taken.
            taken = slice(max(0, left - reach), min(n_col, right + reach))
            depth[taken] = -np.inf
            floor[taken] = np.inf
        return boxes


def _raised(start, high, gap, reach) -> tuple[np.ndarray, np.ndarray]:
    """Each chart's upper profile widened by ``reach`` columns on each side and raised by ``gap``:
    ``returns (start (k + 1,), raised (n + 2 reach k,))``, chart k's ``raised[start[k]:start[k + 1]]``
    covering its columns -reach to m + reach - 1."""
    n_chart = start.shape[0] - 1
    columns = np.diff(start)
    padded_start = start + 2 * reach * np.arange(n_chart + 1)
    padded = np.full(int(padded_start[-1]), -np.inf)
    inside = np.repeat(padded_start[:-1] + reach - start[:-1], columns) + np.arange(int(start[-1]))
    padded[inside] = high
    # Each chart's stretch begins and ends with reach times -inf, so a shift brings in nothing of a
    # neighbour.
    widened = padded.copy()
    for shift in range(1, reach + 1):
        widened[shift:] = np.maximum(widened[shift:], padded[:-shift])
        widened[:-shift] = np.maximum(widened[:-shift], padded[shift:])
    return padded_start, widened + gap


# Where the strip is closed (past its right end) and where a chart's profile has no column (a turn
# narrower than its widest): far above any skyline, and equal, so the difference of the two is 0.
_CLOSED = 1e300


@dataclass
class Outlines:
    """Each chart's profiles in its four quarter turns (see :func:`outlines`): ``height (4, k)`` each
    turn's box height; ``columns (4, k)`` the columns each turn spans; ``lower``: chart k's lower profiles
    as ``(4, widest[k])`` from ``lower_start[k]`` (padded with :data:`_CLOSED`); ``raised_start``,
    ``raised``: per turn, the upper profile widened by a column each side and raised by the gap."""

    width: np.ndarray
    height: np.ndarray
    columns: np.ndarray
    widest: np.ndarray
    lower_start: np.ndarray
    lower: np.ndarray
    raised_start: list
    raised: list
    cell: float
    reach: int  # columns the raised profiles reach past each side (the gap in whole columns)
    gap: float = 0.0
    least: float = 0.0  # the least side of a cave's box worth keeping (see CAVE_QUANTILE)
    pockets: list | None = None  # per chart, None or its :class:`_Pockets`


def outlines(chart, x0, y0, x1, y1, width, height, cell, gap, hollow=None) -> Outlines:
    """The profiles of every chart in its four quarter turns: border segments as for :func:`profiles`
    (chart-local, inside each chart's box ``width, height (k,)``); columns ``cell`` wide; charts end up
    ``gap`` apart. Charts marked ``hollow (k,) bool`` have borders of closed loops (not a box standing for
    a bundle), so their pockets may hold boxes (:class:`_Pockets`)."""
    reach = max(1, int(np.ceil(gap / cell * (1 - 1e-12))))
    n_chart = width.shape[0]
    short = np.minimum(width, height)
    least = float(np.quantile(short, CAVE_QUANTILE)) if short.size else 0.0
    pockets = [None] * n_chart
    find_pockets = CAVES and hollow is not None and chart.size > 0
    if find_pockets:
        # A chart may have a pocket worth a box when its column profiles enclose more than its own area
        # by a box of the least side with a gap round it, beyond what the columns' slant adds.
        area = np.abs(np.bincount(chart, weights=x0 * y1 - x1 * y0, minlength=n_chart)) / 2
        perimeter = np.bincount(chart, weights=np.hypot(x1 - x0, y1 - y0), minlength=n_chart)
        spare = area + (least + 2 * gap) ** 2 + perimeter * cell
        by_chart = np.argsort(chart, kind="stable")
        bounds = np.searchsorted(chart[by_chart], np.arange(n_chart + 1))
        segments, extremes = {}, {}
    widths, heights, columns, lows, raised_starts, raiseds = [], [], [], [], [], []
    for turn in range(4):
        ax, ay = turned(x0, y0, width[chart], height[chart], turn)
        bx, by = turned(x1, y1, width[chart], height[chart], turn)
        w, h = (width, height) if turn % 2 == 0 else (height, width)
        start, low, high = profiles(chart, ax, ay, bx, by, w, cell)
        if find_pockets:
            owner = np.repeat(np.arange(n_chart), np.diff(start))
            enclosed = np.bincount(owner, weights=high - low, minlength=n_chart) * cell
            for k in np.flatnonzero(hollow & (enclosed > spare)).tolist():
                mine = by_chart[bounds[k]:bounds[k + 1]]
                segments.setdefault(k, [None] * 4)[turn] = (ax[mine], ay[mine], bx[mine], by[mine])
                extremes.setdefault(k, [None] * 4)[turn] = (low[start[k]:start[k + 1]], high[start[k]:start[k + 1]])
        raised_start, raised = _raised(start, high, gap, reach)
        widths.append(w)
        heights.append(h)
        columns.append(np.diff(start))
        lows.append(low)
        raised_starts.append(raised_start)
        raiseds.append(raised)
    columns = np.stack(columns)
    widest = columns.max(axis=0)
    lower_start = np.concatenate([[0], np.cumsum(4 * widest)])
    lower = np.full(int(lower_start[-1]), _CLOSED)
    for turn in range(4):
        count = columns[turn]
        rank = np.arange(int(count.sum())) - np.repeat(np.cumsum(count) - count, count)
        lower[np.repeat(lower_start[:-1] + turn * widest, count) + rank] = lows[turn]
    if find_pockets:
        for k, found in segments.items():
            pockets[k] = _Pockets(found, extremes[k], cell, gap, least)
    return Outlines(np.stack(widths), np.stack(heights), columns, widest, lower_start, lower, raised_starts,
                    raiseds, cell, reach, gap, least, pockets)


def _items(shapes: Outlines, turns) -> list:
    """Per chart, what :func:`_strip` reads at each step, sliced once: ``(columns spanned m, lower profiles
    (4, m, 1), its four raised upper profiles, its height in each turn (4, 1), the same as floats, the
    columns each turn spans (4, 1) as floats, the mean height of each lower profile (4, 1), the columns
    each turn spans (4, 1) as integers, the lower profiles laid across (m, 4, 1), its box's width and
    height in each turn as two lists of floats)``; a turn not in ``turns`` has an infinite height, so it
    never wins."""
    allowed = np.full(4, np.inf)
    allowed[list(turns)] = 0.0
    heights = (shapes.height + allowed[:, None]).T.copy()
    lower_start = shapes.lower_start.tolist()
    raised_starts = [s.tolist() for s in shapes.raised_start]
    spans = shapes.columns.T.astype(np.float64)
    # Per chart and turn: its lower profile's mean height over the columns it spans (for the area left
    # under it), all at once: the profiles lie chart after chart, turn after turn, each widest[k] long.
    n_chart = spans.shape[0]
    first = (shapes.lower_start[:-1, None] + np.arange(4)[None, :] * shapes.widest[:, None]).reshape(-1)
    present = np.where(shapes.lower < _CLOSED, shapes.lower, 0.0)
    sums = np.add.reduceat(present, first).reshape(n_chart, 4) if n_chart else np.zeros((0, 4))
    mean_lows = sums / spans
    spans_columns = shapes.columns.T.copy()
    widths, box_heights = shapes.width.T.tolist(), shapes.height.T.tolist()  # per chart, per turn
    pockets = shapes.pockets or [None] * n_chart
    items = []
    for k, m in enumerate(shapes.widest.tolist()):
        low = shapes.lower[lower_start[k]:lower_start[k + 1]].reshape(4, m, 1)
        raised = [shapes.raised[t][raised_starts[t][k]:raised_starts[t][k + 1]] for t in range(4)]
        items.append((m, low, raised, heights[k][:, None], heights[k].tolist(), spans[k][:, None],
                      mean_lows[k][:, None], spans_columns[k][:, None], np.ascontiguousarray(low.transpose(1, 0, 2)),
                      (widths[k], box_heights[k]), pockets[k]))
    return items


def _strip(shapes: Outlines, items, order, columns: int, scratch: dict, limit=np.inf, snug=0.0):
    """Charts in ``order`` down a strip ``columns`` wide (``items``: from :func:`_items`; ``scratch``: the
    skyline's buffer and its sliding windows, kept from one strip of a packing to the next): ``returns
    (x (k,), y (k,), turn (k,), used width, used height)``, each chart's turned box's lower left corner,
    or None as soon as a chart's top passes ``limit``. A chart that fits a cave (:class:`_Caves`) goes
    there, costing no height. Every turn of a chart is tried in one step: its lower profiles, padded to
    its widest turn, slide along a skyline closed past the strip's end; a turn wider than the strip is
    closed out by it. A place's score is the chart's top there, plus ``snug`` times the area it would
    leave empty between its lower profile and the skyline, over its widest span (so a chart that fits a
    hollow can win over one that bridges it)."""
    n_chart = shapes.width.shape[1]
    longest = int(shapes.widest.max(initial=1))
    if scratch.get("sky") is None or scratch["sky"].shape[0] < columns + longest:
        scratch["sky"], scratch["views"] = np.empty(2 * columns + longest), {}
    sky_ends, views = scratch["sky"], scratch["views"]
    sky = sky_ends[:columns]
    sky[:] = 0.0
    sky_ends[columns:] = _CLOSED
    windows = {}
    x_of = np.zeros(n_chart)
    y_of = np.zeros(n_chart)
    turn_of = np.zeros(n_chart, dtype=np.int64)
    cell, gap, reach, smallest = shapes.cell, shapes.gap, shapes.reach, shapes.least
    all_turns = bool(np.isfinite(items[0][4]).all()) if items else True
    in_pockets = sum(p is not None for p in shapes.pockets or ()) * POCKET_BOXES
    caves = _Caves((CAVE_BOXES + 1) * n_chart + 2 * in_pockets + 8, gap, all_turns) if CAVES else None
    if snug:
        running = np.zeros(columns + 1)  # the skyline's running sum, for its sum under any place
        places = np.arange(columns)
    for k in order.tolist():
        m, low, raised, height, heights, span, mean_low, span_columns, low_across, sides, pockets = items[k]
        if caves is not None and caves.count:
            found = caves.take(*sides, heights)
            if found is not None:
                x_of[k], y_of[k], turn_of[k] = found
                if pockets is not None:
                    caves.pockets(pockets.boxes(found[2]), found[0], found[1])
                continue
        window = windows.get(m)
        if window is None:
            view = views.get(m)
            if view is None:
                # (m, places): row i is the skyline from column i on (as sliding_window_view(sky_ends, m).T,
                # read only, without its checks, which cost more than the search for a chart)
                step = sky_ends.strides[0]
                view = views[m] = as_strided(sky_ends, (m, sky_ends.shape[0] - m + 1), (step, step), writeable=False)
            window = windows[m] = view[:, :columns]
        # Narrow charts try every place at once; wider ones every stride-th place first (wider charts
        # take longer strides), then the places round the best of those.
        stride = 1 if m * columns <= FULL_SEARCH else max(STRIDE, m // STRIDE_SHARE)
        if m <= ACROSS_COLUMNS:  # differences as (m, 4, places), reduced over the first axis: twice as fast
            need = (window[:, None, ::stride] - low_across).max(axis=0)
        else:
            need = (window[:, ::stride] - low).max(axis=1)
        top = need + height
        if snug and m >= SNUG_COLUMNS:
            np.cumsum(sky, out=running[1:])
            at = places[::stride]
            # The skyline's sum under each place (clipped past the end, where the chart cannot go).
            under = running[np.minimum(at + span_columns, columns)] - running[at]
            top += snug * (span * (need + mean_low) - under) / m
        turn, x = divmod(int(top.argmin()), top.shape[1])
        if stride == 1:
            y = float(need[turn, x])
        else:
            first = max(0, x * stride - stride + 1)
            near = (window[:, first:x * stride + stride] - low[turn]).max(axis=0)
            x = first + int(near.argmin())
            y = float(near[x - first])
        if y + heights[turn] > limit:
            return None
        profile = raised[turn]
        lo = x - reach
        hi = lo + profile.shape[0]
        cut_lo, cut_hi = max(0, -lo), max(0, hi - columns)
        covered = sky[lo + cut_lo:hi - cut_hi]
        if caves is not None:
            spanned = span_columns[turn, 0]
            caves.under(x, sky[x:x + spanned], y + low[turn, :spanned, 0], cell, reach, smallest)
        np.maximum(covered, profile[cut_lo:profile.shape[0] - cut_hi] + y, out=covered)
        x_of[k], y_of[k], turn_of[k] = x * cell, y, turn
        if pockets is not None and caves is not None:
            caves.pockets(pockets.boxes(turn), x * cell, y)
    every = np.arange(n_chart)
    used_width = float((x_of + shapes.width[turn_of, every]).max(initial=0.0))
    used_height = float((y_of + shapes.height[turn_of, every]).max(initial=0.0))
    return x_of, y_of, turn_of, used_width, used_height


class _Caves:
    """Free boxes under the charts, where the skyline cannot reach, each a gap from everything round it;
    a chart that fits one goes there, in its box, and what is left of the box is split in two.

    Why a box under chart K is a gap from everything: below it, the skyline it rests on already holds
    every chart under it raised by the gap and widened by the gap's columns; above it, K's underside
    less the gap, widened the same way; sideways, a chart that goes down later in the gap's columns
    beside K lands on the skyline K's own widened top has raised above the box, and anything farther
    off is the gap's columns away; boxes of other caves are inset half a gap at their ends. A chart in a
    box keeps the gap to what else goes into that box by the cut. The boxes in a chart's pockets
    (:class:`_Pockets`) join the same list once the chart is down: they lie inside its column profiles,
    which everything else, and every cave, keeps the gap from (on the skyline: its raised profile; in a
    box: the box's own gap and the cut round the chart's box)."""

    def __init__(self, capacity, gap, all_turns):
        self.box = np.zeros((4, capacity))  # x0, y0, x1, y1
        self.short = np.zeros(capacity)  # each box's shorter and longer side, for the quick test
        self.long = np.zeros(capacity)
        self.area = np.zeros(capacity)
        self.count = 0
        self.gap = gap
        self.all_turns = all_turns
        self.failed = None  # the sorted sides of a chart no box could hold, since the last box came

    def _put(self, r, x0, y0, x1, y1):
        self.box[:, r] = (x0, y0, x1, y1)
        w, h = x1 - x0, y1 - y0
        self.short[r], self.long[r], self.area[r] = min(w, h), max(w, h), w * h

    def pockets(self, boxes, x, y):
        """Record the boxes in the pockets of a chart put down with its box's corner at ``x, y``."""
        for x0, y0, x1, y1 in boxes:
            if self.count < self.box.shape[1]:
                self._put(self.count, x + x0, y + y0, x + x1, y + y1)
                self.count += 1
                self.failed = None

    def under(self, x, floor, bottom, cell, reach, smallest):
        """Record boxes between the skyline ``floor`` and a chart's ``bottom`` over its columns from ``x``
        (before the skyline rises over it): each over the run of columns round the deepest place left
        where the cave is at least half as deep (up to :data:`CAVE_BOXES`; the first, where that run's
        floor or roof is uneven, the box of most area round the deepest place: :func:`_roomiest`), a gap
        below the chart (also sideways) and inset by half a gap at each end, so that boxes side by side
        are a gap apart."""
        if bottom.shape[0] < 2 * reach + 2 or float((bottom - floor).max()) - self.gap < smallest:
            return
        ceiling = bottom.copy()
        for shift in range(1, reach + 1):
            np.minimum(ceiling[shift:], bottom[:-shift], out=ceiling[shift:])
            np.minimum(ceiling[:-shift], bottom[shift:], out=ceiling[:-shift])
        ceiling -= self.gap
        depth = ceiling - floor
        for found in range(CAVE_BOXES):  # the deepest run, then the deepest beside those before
            deepest = int(depth.argmax())
            deep = float(depth[deepest])
            if deep < smallest:
                return
            shallow = depth < 0.5 * deep
            # The first shallow column on each side (argmax finds the first True, or 0 when there is none).
            left = deepest - int(shallow[deepest::-1].argmax())
            left = left + 1 if shallow[left] else 0
            right = deepest + int(shallow[deepest:].argmax())
            right = right if shallow[right] else shallow.shape[0]
            y0, y1 = float(floor[left:right].max()), float(ceiling[left:right].min())
            if found == 0 and y1 - y0 < CAVE_TALL * deep:
                left, right = _roomiest(deepest, np.where(depth == -np.inf, np.inf, floor), ceiling, cell,
                                        self.gap, smallest)
                y0, y1 = float(floor[left:right].max()), float(ceiling[left:right].min())
            x0, x1 = (x + left) * cell + self.gap / 2, (x + right) * cell - self.gap / 2
            if y1 - y0 >= smallest and x1 - x0 >= smallest and self.count < self.box.shape[1]:
                self._put(self.count, x0, y0, x1, y1)
                self.count += 1
                self.failed = None
            depth[left:right] = -np.inf

    def take(self, width, height, heights):
        """The tightest box that holds a chart of ``width, height`` (4 floats each, per turn) in some
        allowed turn (``heights``: infinite for a turn not allowed): ``returns (x, y, turn)`` with the
        box split round it, or None."""
        n = self.count
        if self.all_turns:  # a box holds the chart in some turn when its sides, sorted, hold the chart's
            a, b = (width[0], height[0]) if width[0] <= height[0] else (height[0], width[0])
            failed = self.failed
            if failed is not None and a >= failed[0] and b >= failed[1]:
                return None  # no smaller than a chart that found no box, and no box came since
            fits = (self.short[:n] >= a) & (self.long[:n] >= b)
            if not fits.any():
                self.failed = (a, b)
                return None
        else:
            x0, y0, x1, y1 = self.box[:, :n]
            room_w, room_h = x1 - x0, y1 - y0
            fits = np.zeros(n, dtype=bool)
            for turn in range(4):
                if math.isfinite(heights[turn]):
                    fits |= (room_w >= width[turn]) & (room_h >= height[turn])
            if not fits.any():
                return None
        r = int(np.where(fits, self.area[:n], np.inf).argmin())
        bx0, by0, bx1, by1 = self.box[:, r].tolist()
        for turn in range(4):  # the first allowed turn that fits this box
            if math.isfinite(heights[turn]) and bx1 - bx0 >= width[turn] and by1 - by0 >= height[turn]:
                break
        w, h, gap = width[turn], height[turn], self.gap
        # What is left, as two boxes a gap from the chart, the larger one whole (a guillotine cut).
        if bx1 - bx0 - w > by1 - by0 - h:
            first, second = (bx0 + w + gap, by0, bx1, by1), (bx0, by0 + h + gap, bx0 + w, by1)
        else:
            first, second = (bx0, by0 + h + gap, bx1, by1), (bx0 + w + gap, by0, bx1, by0 + h)
        self._put(r, *first)
        if self.count < self.box.shape[1]:
            self._put(self.count, *second)
            self.count += 1
        return bx0, by0, turn


def nest(shapes: Outlines, area, gap, turns=(0, 1, 2, 3)) -> Placement:
    """Pack the charts into a square: ``returns`` :class:`Placement`, every chart at least ``gap`` from
    the next and half of it from the border. Two packings are tried, each at up to :data:`WIDTH_TRIES`
    strip widths: largest ``area (k,)`` first, each chart where its top ends lowest; and longest short
    side first, each chart where its top plus :data:`SNUG` times the area it leaves empty under it is
    least (each wins on some meshes: CAD parts of flat pieces, scans of blobs). A strip that rises above
    the best square so far stops there; the squarest wins (ties: the first). The second packing starts at
    the width the first one's best strip points to."""
    area = np.asarray(area, dtype=np.float64)
    short_side = np.minimum(shapes.width[0], shapes.height[0])
    cell = shapes.cell
    # The square is at least as wide as any chart is long (in some turn it stands that tall): so is the strip.
    widest = int(shapes.columns.max(initial=1))
    box_area = float(np.sum((shapes.width[0] + gap) * (shapes.height[0] + gap)))
    first_columns = max(widest, int(np.ceil(np.sqrt(box_area / EXPECTED_DENSITY) / cell)))
    items = _items(shapes, turns)
    scratch = {}
    best = None
    start = first_columns  # the second packing starts at the width the first one's best strip points to
    for index, (key, snug) in enumerate(((area, 0.0), (short_side, SNUG))):
        order = np.argsort(-key, kind="stable")
        columns = start
        tried = set()
        for _ in range(WIDTH_TRIES):
            tried.add(columns)
            packed = _strip(shapes, items, order, columns, scratch, best[0] if best else np.inf, snug)
            if packed is None:  # it rose above the best square so far: a wider strip next
                following = int(columns * 1.05) + 1
            else:
                x_of, y_of, turn_of, used_w, used_h = packed
                side = max(used_w, used_h)
                # The next strip: as wide as a square of the area this one took.
                following = max(widest, int(np.ceil(np.sqrt(columns * cell * used_h) / cell)))
                if best is None or side < best[0]:
                    best = (side, x_of, y_of, turn_of, columns)
                    if index == 0:
                        start = following
            if following in tried:
                break
            columns = following
    side, x_of, y_of, turn_of, _ = best
    return Placement(x_of + gap / 2, y_of + gap / 2, turn_of, side + gap)
