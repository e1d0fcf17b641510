# SPDX-License-Identifier: GPL-3.0-or-later
"""Packing charts by their outlines: exact profiles, charts kept a gap apart, nesting that beats boxes."""

import numpy as np
import pytest

from addon.core import nesting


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
