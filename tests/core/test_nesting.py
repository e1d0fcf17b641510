# SPDX-License-Identifier: GPL-3.0-or-later
"""Packing charts by their outlines: exact profiles, charts kept a gap apart, nesting that beats boxes."""

import numpy as np
import pytest

from addon.core.uv import nesting


def _star_polygon(rng, points=12):
    """A random simple polygon round its centre (concave in places), counter-clockwise, in its box."""
    angle = np.sort(rng.uniform(0, 2 * np.pi, points))
    radius = rng.uniform(0.3, 1.0, points)
    xy = np.stack([radius * np.cos(angle), radius * np.sin(angle)], axis=1) * rng.uniform(0.5, 2.0, 2)
    return xy - xy.min(axis=0)


def _segments(polygons):
    chart = np.concatenate([np.full(len(p), k) for k, p in enumerate(polygons)])
    start = np.concatenate(polygons)
    end = np.concatenate([np.roll(p, -1, axis=0) for p in polygons])
    size = np.array([p.max(axis=0) for p in polygons])
    return chart, start, end, size


def _clipped_extremes(a, b, left, right):
    """The lowest and highest y of segment a -> b within the strip left <= x <= right (None if outside),
    by clipping the segment to the strip: an independent way to the same column extremes."""
    (x0, y0), (x1, y1) = a, b
    if max(x0, x1) < left or min(x0, x1) > right:
        return None
    if x0 == x1:
        return min(y0, y1), max(y0, y1)
    t0, t1 = sorted(((left - x0) / (x1 - x0), (right - x0) / (x1 - x0)))
    t0, t1 = max(t0, 0.0), min(t1, 1.0)
    ys = [y0 + t * (y1 - y0) for t in (t0, t1)]
    return min(ys), max(ys)


def test_profiles_are_each_columns_exact_extremes():
    rng = np.random.default_rng(4)
    polygons = [_star_polygon(rng) for _ in range(12)]
    chart, start, end, size = _segments(polygons)
    cell = 0.137
    first, low, high = nesting.profiles(chart, start[:, 0], start[:, 1], end[:, 0], end[:, 1], size[:, 0], cell)
    for k, polygon in enumerate(polygons):
        columns = first[k + 1] - first[k]
        assert columns == int(size[k, 0] // cell) + 1
        for j in range(columns):
            found = [e for e in (_clipped_extremes(a, b, j * cell, (j + 1) * cell)
                                 for a, b in zip(polygon, np.roll(polygon, -1, axis=0), strict=True)) if e]
            np.testing.assert_allclose(low[first[k] + j], min(e[0] for e in found), atol=1e-12)
            np.testing.assert_allclose(high[first[k] + j], max(e[1] for e in found), atol=1e-12)


def _place(polygons, gap, cell, turns=(0, 1, 2, 3)):
    chart, start, end, size = _segments(polygons)
    shapes = nesting.outlines(chart, start[:, 0], start[:, 1], end[:, 0], end[:, 1], size[:, 0], size[:, 1],
                              cell, gap)
    placement = nesting.nest(shapes, size[:, 0] * size[:, 1], gap, turns)
    placed = []
    for k, polygon in enumerate(polygons):
        x, y = nesting.turned(polygon[:, 0], polygon[:, 1], size[k, 0], size[k, 1], int(placement.turn[k]))
        placed.append(np.stack([x + placement.x[k], y + placement.y[k]], axis=1))
    return placement, placed


def _signed_area(polygon):
    x, y = polygon[:, 0], polygon[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def _inside(point, polygon):
    x, y = point
    a, b = polygon, np.roll(polygon, -1, axis=0)
    crosses = (a[:, 1] > y) != (b[:, 1] > y)
    at = a[:, 0] + (y - a[:, 1]) / np.where(crosses, b[:, 1] - a[:, 1], 1.0) * (b[:, 0] - a[:, 0])
    return bool(np.count_nonzero(crosses & (at > x)) % 2)


def _outline_samples(polygon, step):
    a, b = polygon, np.roll(polygon, -1, axis=0)
    pieces = [a[i] + np.linspace(0, 1, int(np.ceil(np.linalg.norm(b[i] - a[i]) / step)) + 1)[:, None] * (b[i] - a[i])
              for i in range(len(a))]
    return np.concatenate(pieces)


@pytest.mark.parametrize(("gap", "cell"), [(0.05, 0.05), (0.2, 0.2), (0.2, 0.08)],
                         ids=["a column a gap", "wide gap", "a gap of three columns"])
def test_nested_charts_stay_a_gap_apart_inside_the_square_and_are_never_mirrored(gap, cell):
    rng = np.random.default_rng(11)
    polygons = [_star_polygon(rng) for _ in range(30)]
    placement, placed = _place(polygons, gap, cell=cell)
    _assert_apart(polygons, placement, placed, gap)


def _assert_apart(polygons, placement, placed, gap):
    samples = [_outline_samples(p, gap / 10) for p in placed]
    for k, polygon in enumerate(placed):
        assert _signed_area(polygon) == pytest.approx(_signed_area(polygons[k]))  # turned, not mirrored
        assert polygon.min() >= gap / 2 - 1e-9 and polygon.max() <= placement.side - gap / 2 + 1e-9
        for other in range(k + 1, len(placed)):
            low, high = placed[other].min(axis=0), placed[other].max(axis=0)
            if (polygon.min(axis=0) > high + gap).any() or (polygon.max(axis=0) < low - gap).any():
                continue  # boxes a gap apart: so are the outlines
            # Outlines at least a gap apart along x or along y (what keeps texels apart)...
            near = samples[k][((samples[k] > low - gap) & (samples[k] < high + gap)).all(axis=1)]
            d = np.abs(near[:, None, :] - samples[other][None, :, :]).max(axis=2)
            assert d.min(initial=np.inf) >= gap * (1 - 1e-6) - gap / 10
            # ... and neither inside the other.
            assert not _inside(placed[other][0], polygon) and not _inside(polygon[0], placed[other])


def _arch(width, height, leg, roof):
    """An arch: a box of ``width`` by ``height`` with a cave ``width - 2 leg`` wide and ``height - roof``
    tall cut from the middle of its bottom side, counter-clockwise."""
    return np.array([[0, 0], [leg, 0], [leg, height - roof], [width - leg, height - roof], [width - leg, 0],
                     [width, 0], [width, height], [0, height]], dtype=float)


@pytest.mark.parametrize("columns_per_gap", [1, 3])
def test_small_charts_go_into_the_caves_under_arches_and_stay_a_gap_apart(monkeypatch, columns_per_gap):
    # A skyline cannot reach under an arch; the caves keep free boxes there, and the small squares that fit
    # go in (in one of the four turns), still a gap from everything.
    gap = 0.05
    polygons = [_arch(3.0, 2.0, 0.5, 0.5) for _ in range(6)]
    polygons += [np.array([[0, 0], [0.4, 0], [0.4, 0.4], [0, 0.4]], dtype=float) for _ in range(40)]
    # Slabs a hair shorter than a cave is tall (1.5): each would touch the roof, so none may go in.
    polygons += [np.array([[0, 0], [0.3, 0], [0.3, 1.48], [0, 1.48]], dtype=float) for _ in range(6)]
    placement, placed = _place(polygons, gap, cell=gap / columns_per_gap)
    _assert_apart(polygons, placement, placed, gap)
    arches = [(p.min(axis=0), p.max(axis=0)) for p in placed[:6]]

    def in_a_cave(p):
        return any((p.min(axis=0) > low).all() and (p.max(axis=0) < high).all() for low, high in arches)

    assert sum(in_a_cave(p) for p in placed[6:46]) >= 12  # each cave holds two squares side by side, or more
    covered = sum(_signed_area(p) for p in placed) / placement.side ** 2
    monkeypatch.setattr(nesting, "CAVES", False)
    without, placed_without = _place(polygons, gap, cell=gap / columns_per_gap)
    assert covered > 1.1 * sum(_signed_area(p) for p in placed_without) / without.side ** 2


def test_charts_allowed_only_half_turns_keep_to_them_in_caves_too():
    gap = 0.05
    polygons = [_arch(3.0, 2.0, 0.5, 0.5) for _ in range(4)]
    polygons += [np.array([[0, 0], [0.25, 0], [0.25, 0.25], [0, 0.25]], dtype=float) for _ in range(20)]
    # Bars that fit a cave (under 1.5 tall) only lying down, a quarter turn they may not take; they come
    # before the squares in both packings (larger, and with the longer short side).
    polygons += [np.array([[0, 0], [0.3, 0], [0.3, 1.55], [0, 1.55]], dtype=float) for _ in range(10)]
    placement, placed = _place(polygons, gap, cell=gap, turns=(0, 2))
    assert set(placement.turn.tolist()) <= {0, 2}
    _assert_apart(polygons, placement, placed, gap)
    arches = [(p.min(axis=0), p.max(axis=0)) for p in placed[:4]]

    def in_a_cave(p):
        return any((p.min(axis=0) > low).all() and (p.max(axis=0) < high).all() for low, high in arches)

    assert any(in_a_cave(p) for p in placed[4:24]) and not any(in_a_cave(p) for p in placed[24:])
    # A cave alone (the packing above may stand the arches on their heads, where the bars need no cave): a
    # bar that fits a cave's box only turned goes there only when the turn is allowed.
    width, height = [0.3, 1.55, 0.3, 1.55], [1.55, 0.3, 1.55, 0.3]
    for allowed, expected in (((0, 2), None), ((0, 1, 2, 3), 1)):
        caves = nesting._Caves(8, gap, all_turns=len(allowed) == 4)
        caves._put(0, 0.0, 0.0, 1.8, 1.45)
        caves.count = 1
        heights = [height[t] if t in allowed else np.inf for t in range(4)]
        found = caves.take(width, height, heights)
        assert (found if found is None else found[2]) == expected


def test_right_triangles_nest_in_pairs_where_their_boxes_could_not():
    # Right triangles fill half their boxes: packed as boxes they cover under half the square; nested,
    # each turned against the next, they cover far more.
    rng = np.random.default_rng(2)
    polygons = []
    for _ in range(40):
        w, h = rng.uniform(0.8, 1.2, 2)
        polygons.append(np.array([[0.0, 0.0], [w, 0.0], [0.0, h]]))
    placement, placed = _place(polygons, 0.01, cell=0.01)
    covered = sum(_signed_area(p) for p in placed) / placement.side ** 2
    assert covered > 0.55


def test_bundles_keep_boxes_a_gap_apart_within_their_extent():
    rng = np.random.default_rng(5)
    size = rng.uniform(0.1, 1.0, (300, 2))
    gap = 0.05
    bundle, offset, extent = nesting.bundles(size, gap, 4.0)
    assert (offset >= 0).all() and (offset + size <= extent[bundle] + 1e-12).all()
    assert np.allclose(extent, [np.max(offset[bundle == b] + size[bundle == b], axis=0) for b in range(len(extent))])
    for b in range(len(extent)):
        members = np.flatnonzero(bundle == b)
        low, high = offset[members], offset[members] + size[members]
        left, right = np.triu_indices(members.size, 1)
        apart = np.maximum.reduce([low[right, 0] - high[left, 0], low[left, 0] - high[right, 0],
                                   low[right, 1] - high[left, 1], low[left, 1] - high[right, 1]])
        assert apart.min(initial=np.inf) >= gap * (1 - 1e-9)
    assert (extent[:, 0] <= 4.0 + 1e-9).all()


def _square(low, high, clockwise=False):
    (x0, y0), (x1, y1) = low, high
    loop = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], dtype=float)
    return loop[::-1] if clockwise else loop


def _ring(side, hole):
    """A square frame ``side`` across round a square hole ``hole`` across (its inner loop clockwise)."""
    inset = (side - hole) / 2
    return [_square((0, 0), (side, side)), _square((inset, inset), (side - inset, side - inset), clockwise=True)]


def _hollow_c(side, wall):
    """A C: a square ``side`` across with a slot ``wall`` from three of its sides, open to the right."""
    return [np.array([[0, 0], [side, 0], [side, wall], [wall, wall], [wall, side - wall], [side, side - wall],
                      [side, side], [0, side]], dtype=float)]


def _place_loops(charts, gap, cell, hollow=True, turns=(0, 1, 2, 3)):
    """Charts of one or more loops each (the outer one counter-clockwise, holes clockwise), nested."""
    chart = np.concatenate([np.full(len(loop), k) for k, loops in enumerate(charts) for loop in loops])
    start = np.concatenate([loop for loops in charts for loop in loops])
    end = np.concatenate([np.roll(loop, -1, axis=0) for loops in charts for loop in loops])
    size = np.array([loops[0].max(axis=0) for loops in charts])
    shapes = nesting.outlines(chart, start[:, 0], start[:, 1], end[:, 0], end[:, 1], size[:, 0], size[:, 1],
                              cell, gap, hollow=np.full(len(charts), True) if hollow else None)
    placement = nesting.nest(shapes, size[:, 0] * size[:, 1], gap, turns)
    placed = []
    for k, loops in enumerate(charts):
        moved = []
        for loop in loops:
            x, y = nesting.turned(loop[:, 0], loop[:, 1], size[k, 0], size[k, 1], int(placement.turn[k]))
            moved.append(np.stack([x + placement.x[k], y + placement.y[k]], axis=1))
        placed.append(moved)
    return placement, placed


def _in_region(point, loops):
    """Inside a chart of loops: an odd number of its loops round the point."""
    return sum(_inside(point, loop) for loop in loops) % 2 == 1


def _assert_loops_apart(placement, placed, gap):
    samples = [np.concatenate([_outline_samples(loop, gap / 10) for loop in loops]) for loops in placed]
    for k, loops in enumerate(placed):
        assert samples[k].min() >= gap / 2 - 1e-9 and samples[k].max() <= placement.side - gap / 2 + 1e-9
        for other in range(k + 1, len(placed)):
            low, high = placed[other][0].min(axis=0), placed[other][0].max(axis=0)
            if (loops[0].min(axis=0) > high + gap).any() or (loops[0].max(axis=0) < low - gap).any():
                continue  # boxes a gap apart: so are the outlines
            near = samples[k][((samples[k] > low - gap) & (samples[k] < high + gap)).all(axis=1)]
            d = np.abs(near[:, None, :] - samples[other][None, :, :]).max(axis=2)
            assert d.min(initial=np.inf) >= gap * (1 - 1e-6) - gap / 10
            assert not _in_region(placed[other][0][0], loops) and not _in_region(loops[0][0], placed[other])


@pytest.mark.parametrize("columns_per_gap", [1, 3])
def test_small_charts_go_into_holes_and_hollows_and_stay_a_gap_apart(monkeypatch, columns_per_gap):
    # A skyline sees a ring as solid and a C as closed over its slot: the pockets keep free boxes in both,
    # a gap from the chart's border and from everything else, and the small squares go in.
    gap = 0.05
    charts = [_ring(2.0, 1.4) for _ in range(4)] + [_hollow_c(2.0, 0.3) for _ in range(2)]
    charts += [[_square((0, 0), (0.4, 0.4))] for _ in range(40)]
    # Squares a hair too large for a hole with a gap round it (1.4 - 2 gaps): none may go into one.
    charts += [[_square((0, 0), (1.31, 1.31))] for _ in range(4)]
    placement, placed = _place_loops(charts, gap, cell=gap / columns_per_gap)
    _assert_loops_apart(placement, placed, gap)
    holes = [(loops[1].min(axis=0), loops[1].max(axis=0)) for loops in placed[:4]]
    slots = [(loops[0].min(axis=0), loops[0].max(axis=0)) for loops in placed[4:6]]

    def in_a_hole(loops, pockets=holes):
        return any((loops[0].min(axis=0) > low).all() and (loops[0].max(axis=0) < high).all() for low, high in pockets)

    # Each hole holds two by two, or more; each slot some (the rest go in the caves between the rings).
    assert sum(in_a_hole(loops) for loops in placed[6:46]) >= 12
    assert sum(in_a_hole(loops, holes + slots) for loops in placed[6:46]) >= 16
    assert not any(in_a_hole(loops) for loops in placed[46:])
    covered = 4 * (2.0 ** 2 - 1.4 ** 2) + 2 * (4.0 - 1.4 * 1.7) + 40 * 0.16 + 4 * 1.31 ** 2
    _, placed_solid = _place_loops(charts, gap, cell=gap / columns_per_gap, hollow=False)
    without = _place_loops(charts, gap, cell=gap / columns_per_gap, hollow=False)[0]
    assert not any(in_a_hole(loops) for loops in placed_solid[6:])
    assert covered / placement.side ** 2 > 1.1 * covered / without.side ** 2


def _pockets(loops_of_charts, gap, cell, hollow=None):
    chart = np.concatenate([np.full(len(loop), k) for k, loops in enumerate(loops_of_charts) for loop in loops])
    start = np.concatenate([loop for loops in loops_of_charts for loop in loops])
    end = np.concatenate([np.roll(loop, -1, axis=0) for loops in loops_of_charts for loop in loops])
    size = np.array([loops[0].max(axis=0) for loops in loops_of_charts])
    hollow = np.full(len(loops_of_charts), True) if hollow is None else np.asarray(hollow)
    return nesting.outlines(chart, start[:, 0], start[:, 1], end[:, 0], end[:, 1], size[:, 0], size[:, 1], cell,
                            gap, hollow=hollow).pockets


def test_pockets_are_in_holes_and_hollows_only_and_a_gap_from_the_border():
    # A thick ring: its one box per turn is in the hole, not in the ring's own thickness, not outside it.
    gap, cell = 0.05, 0.05
    small = [[_square((0, 0), (0.2, 0.2))] for _ in range(12)]  # so that a box 0.2 across is worth keeping
    ring = _ring(4.0, 1.4)
    # An L: what its columns leave above its foot is open to the skyline, no pocket.
    ell = [np.array([[0, 0], [3, 0], [3, 0.5], [0.5, 0.5], [0.5, 3], [0, 3]], dtype=float)]
    pockets = _pockets([ring, ell, *small], gap, cell)
    assert pockets[1] is None or not any(pockets[1].boxes(turn) for turn in range(4))
    for turn in range(4):
        (x0, y0, x1, y1), = pockets[0].boxes(turn)
        assert min(x0, y0) >= 1.3 + gap - 1e-9 and max(x1, y1) <= 2.7 - gap + 1e-9
        assert min(x1 - x0, y1 - y0) >= 1.4 - 2 * gap - 4 * cell
    # A ring with a slot from its top: the slot is a pocket only in the turns where it opens sideways.
    slotted = [np.array([[0, 0], [4, 0], [4, 4], [3.5, 4], [3.5, 2.2], [2.5, 2.2], [2.5, 4], [0, 4]], dtype=float),
               _square((0.5, 0.5), (1.9, 1.9), clockwise=True)]
    pockets = _pockets([slotted, *small], gap, cell)
    for turn in (0, 2):
        hole = (0.5, 0.5, 1.9, 1.9) if turn == 0 else (2.1, 2.1, 3.5, 3.5)
        boxes = pockets[0].boxes(turn)
        assert boxes and all(x0 >= hole[0] and y0 >= hole[1] and x1 <= hole[2] and y1 <= hole[3]
                             for x0, y0, x1, y1 in boxes)
    assert all(len(pockets[0].boxes(turn)) == 2 for turn in (1, 3))  # the hole's and the slot's
    # A box standing for a bundle (its floor and roof alone) has no inside to tell a pocket by; a solid
    # square has no pocket.
    floor_roof = [np.array([[0.0, 0.0], [2.0, 0.0]]), np.array([[2.0, 2.0], [0.0, 2.0]])]
    pockets = _pockets([floor_roof, [_square((0, 0), (2, 2))], *small], gap, cell, hollow=[False] + [True] * 13)
    assert pockets[0] is None and pockets[1] is None


@pytest.mark.parametrize("columns_per_gap", [1, 3])
def test_pocket_boxes_keep_a_gap_from_a_slanting_border(columns_per_gap):
    # A diamond-shaped hole, its sides at every slant to the cells: each box in it keeps the gap (measured
    # along x or y, as texels are) from the hole's border, wherever the border only clips a cell.
    gap = 0.05
    cell = gap / columns_per_gap
    rng = np.random.default_rng(3)
    small = [[_square((0, 0), (0.1, 0.1))] for _ in range(12)]
    for _ in range(6):
        centre, radius = 1.5 + rng.uniform(0, cell, 2), rng.uniform(0.8, 1.0)
        angle = rng.uniform(0, np.pi / 2) + np.arange(8)[::-1] * np.pi / 4  # clockwise
        hole = centre + radius * np.stack([np.cos(angle), np.sin(angle)], axis=1)
        pockets = _pockets([[_square((0, 0), (3.0 + cell, 3.0 + cell)), hole], *small], gap, cell)
        for turn in range(4):
            boxes = pockets[0].boxes(turn)
            assert boxes
            for x0, y0, x1, y1 in boxes:
                # The box's corners in the turn's frame, back in the chart's own (a quarter turn the other way).
                x, y = nesting.turned(np.array([x0, x1, x1, x0]), np.array([y0, y0, y1, y1]), 3.0 + cell,
                                      3.0 + cell, (4 - turn) % 4)
                assert all(_inside(point, hole) for point in zip(x, y, strict=True))  # the hole is convex
                grown = (x.min() - gap * (1 - 1e-9), y.min() - gap * (1 - 1e-9), x.max() + gap * (1 - 1e-9),
                         y.max() + gap * (1 - 1e-9))
                assert not any(_meets_box(a, b, grown) for a, b in zip(hole, np.roll(hole, -1, axis=0), strict=True))


def _meets_box(a, b, box):
    """Whether segment a -> b meets the open box (x0, y0, x1, y1), by clipping it (Liang and Barsky)."""
    low, high = 0.0, 1.0
    for start, step, lo, hi in ((a[0], b[0] - a[0], box[0], box[2]), (a[1], b[1] - a[1], box[1], box[3])):
        if step == 0:
            if not lo < start < hi:
                return False
            continue
        t0, t1 = sorted(((lo - start) / step, (hi - start) / step))
        low, high = max(low, t0), min(high, t1)
    return low < high


def test_a_caves_first_box_is_the_roomiest_round_its_deepest_place():
    # An uneven floor under a flat roof: the run of columns at least half as deep as the deepest holds a
    # shallow box only; the box kept instead has the most area of all runs round the deepest column (by
    # brute force), and lies between the floor and the roof less the gap.
    rng = np.random.default_rng(8)
    gap, cell, least = 0.05, 0.05, 0.1
    roomier = 0
    for _ in range(30):
        m = int(rng.integers(8, 40))
        floor = rng.uniform(0.0, 1.0, m) * rng.uniform(0.2, 1.0)
        roof = 2.0 + gap
        caves = nesting._Caves(16, gap, all_turns=True)
        caves.under(0, floor, np.full(m, roof), cell, 1, least)
        x0, y0, x1, y1 = caves.box[:, 0]
        left, right = int(round((x0 - gap / 2) / cell)), int(round((x1 + gap / 2) / cell))
        assert y0 == pytest.approx(floor[left:right].max()) and y1 == pytest.approx(roof - gap)
        depth = roof - gap - floor
        deepest = int(depth.argmax())
        half = depth >= 0.5 * depth[deepest]
        run_left = deepest - (np.flatnonzero(~half[:deepest + 1][::-1])[:1].tolist() or [deepest + 1])[0] + 1
        run_right = deepest + (np.flatnonzero(~half[deepest:])[:1].tolist() or [m - deepest])[0]
        if roof - gap - floor[run_left:run_right].max() < nesting.CAVE_TALL * depth[deepest]:
            best = max(((r - l) * cell - gap) * (roof - gap - floor[l:r].max())
                       for l in range(deepest + 1) for r in range(deepest + 1, m + 1) if (r - l) * cell - gap >= least)
            assert (x1 - x0) * (y1 - y0) == pytest.approx(best)
            roomier += 1
        else:
            assert (left, right) == (run_left, run_right)
    assert roomier >= 5


def test_the_roomiest_box_round_a_column_is_the_largest_of_all_runs_by_brute_force():
    # The search caves and pockets share: uneven floors and roofs, some columns no box may cross (an
    # infinite floor), with and without an inset at the ends; the run it returns holds the box of most
    # area of every run through the deepest column whose sides are both at least the least side.
    rng = np.random.default_rng(11)
    cell, least = 0.1, 0.25
    for trial in range(60):
        m = int(rng.integers(3, 30))
        floor = rng.uniform(0.0, 1.0, m)
        roof = floor + rng.uniform(0.0, 2.0, m)
        floor[rng.random(m) < 0.15] = np.inf
        deepest = int(np.argmax(roof - floor))
        inset = 0.0 if trial % 2 else 0.05

        def area(l, r, floor=floor, roof=roof, inset=inset):
            rows, across = roof[l:r].min() - floor[l:r].max(), (r - l) * cell - inset
            return rows * across if rows >= least and across >= least else -1.0

        best = max(area(l, r) for l in range(deepest + 1) for r in range(deepest + 1, m + 1))
        left, right = nesting._roomiest(deepest, floor, roof, cell, inset, least)
        assert left <= deepest < right
        if best > 0:
            assert area(left, right) == pytest.approx(best)
        else:
            assert (left, right) == (deepest, deepest + 1)


def test_a_ring_that_went_into_a_cave_still_takes_squares_in_its_hole():
    # Arches first (largest), then rings small enough for their caves, then squares that fit a ring's
    # hole: a ring in a cave brings its hole's box along, and everything stays a gap apart. Unturned,
    # an arch's cave opens downwards, so what lies in one went there through the cave.
    gap = 0.05
    charts = [[_arch(3.0, 2.0, 0.5, 0.5)] for _ in range(3)] + [_ring(1.2, 0.8) for _ in range(6)]
    charts += [[_square((0, 0), (0.3, 0.3))] for _ in range(30)]
    placement, placed = _place_loops(charts, gap, cell=gap, turns=(0,))
    _assert_loops_apart(placement, placed, gap)

    def within(loops, low, high):  # a cave's floor may be the square's border, where its arch stands too
        return (loops[0].min(axis=0) >= low - 1e-9).all() and (loops[0].max(axis=0) <= high + 1e-9).all()

    caves = [(loops[0].min(axis=0), loops[0].max(axis=0)) for loops in placed[:3]]
    rings_in_caves = [loops for loops in placed[3:9] if any(within(loops, *cave) for cave in caves)]
    assert rings_in_caves
    holes = [(loops[1].min(axis=0), loops[1].max(axis=0)) for loops in rings_in_caves]
    assert any(within(square, *hole) for square in placed[9:] for hole in holes)
