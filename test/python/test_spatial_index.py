"""The region query of the map server's spatial index returns exactly the elements a brute force finds."""
import math

import numpy as np
import pytest

from dkff_localization.hd_map import HdMapData, Landmark, Polyline, SpatialIndex


def random_map(rng, n_polylines=60, n_landmarks=40, extent_m=400.0):
    polylines = []
    for i in range(n_polylines):
        n = int(rng.integers(1, 12))  # includes single-point polylines
        start = rng.uniform(-extent_m, extent_m, 2)
        # Mixed step lengths: many shorter than a cell, some spanning several cells.
        steps = rng.normal(0.0, 1.0, (n - 1, 2)) * rng.choice([2.0, 20.0, 150.0], size=(n - 1, 1))
        xy = np.vstack((start, start + np.cumsum(steps, axis=0)))
        z = rng.uniform(-50.0, 50.0, (n, 1))
        polylines.append(Polyline(1000 + i, "line_thin", "solid", np.hstack((xy, z))))
    landmarks = [Landmark(5000 + i, "traffic_sign", "de205", np.append(rng.uniform(-extent_m, extent_m, 2),
                                                                      rng.uniform(0.0, 5.0)))
                 for i in range(n_landmarks)]
    return HdMapData("utm", 49.0, 8.4, 0.0, polylines, landmarks)


def point_segment_distance(p, a, b):
    """Written independently of the index: projection onto the segment, clamped, in plain Python."""
    ax, ay, bx, by = a[0], a[1], b[0], b[1]
    dx, dy = bx - ax, by - ay
    length_sq = dx * dx + dy * dy
    t = 0.0 if length_sq == 0.0 else max(0.0, min(1.0, ((p[0] - ax) * dx + (p[1] - ay) * dy) / length_sq))
    return math.hypot(p[0] - (ax + t * dx), p[1] - (ay + t * dy))


def brute_force(hd_map, centre, radius):
    polys = []
    for i, pl in enumerate(hd_map.polylines):
        pts = pl.points if len(pl.points) > 1 else np.vstack((pl.points, pl.points))
        if any(point_segment_distance(centre, pts[k], pts[k + 1]) <= radius for k in range(len(pts) - 1)):
            polys.append(i)
    lms = [i for i, lm in enumerate(hd_map.landmarks)
           if math.hypot(lm.position[0] - centre[0], lm.position[1] - centre[1]) <= radius]
    return polys, lms


@pytest.mark.parametrize("seed,cell_size_m", [(1, 25.0), (2, 7.0), (3, 100.0), (4, 1.0)])
def test_region_query_equals_brute_force_on_random_maps(seed, cell_size_m):
    rng = np.random.default_rng(seed)
    hd_map = random_map(rng)
    index = SpatialIndex(hd_map, cell_size_m)
    found_something = 0
    for _ in range(150):
        centre = rng.uniform(-500.0, 500.0, 2)
        radius = float(rng.choice([0.0, 1.0, 10.0, 60.0, 250.0, 2000.0]))
        polys, lms = index.query(centre, radius)
        expected_polys, expected_lms = brute_force(hd_map, centre, radius)
        assert polys.tolist() == expected_polys, (centre, radius)
        assert lms.tolist() == expected_lms, (centre, radius)
        found_something += len(expected_polys) + len(expected_lms) > 0
    assert found_something > 50  # the random queries exercise non-trivial answers


def test_region_returns_whole_elements_with_their_ids_and_ignores_height():
    # A 1 km straight line along x; only its middle is within 5 m of the centre: it comes back whole.
    line = Polyline(77, "road_border", "", [[-500.0, 0.0, 120.0], [0.0, 0.0, 130.0], [500.0, 0.0, 140.0]])
    far = Polyline(78, "road_border", "", [[0.0, 50.0, 0.0], [10.0, 50.0, 0.0]])
    sign = Landmark(9, "traffic_sign", "de301", [3.0, 3.0, 300.0])
    hd_map = HdMapData("local_cartesian", 48.0, 11.0, 500.0, [line, far], [sign])
    region = SpatialIndex(hd_map).region(hd_map, (1.0, 2.0), 5.0)
    assert [p.id for p in region.polylines] == [77]
    np.testing.assert_array_equal(region.polylines[0].points, line.points)
    assert [m.id for m in region.landmarks] == [9]  # 300 m up, but the region is a vertical cylinder
    assert (region.projection, region.origin_latitude, region.origin_altitude) == ("local_cartesian", 48.0, 500.0)


def test_circle_boundary_is_inclusive_and_far_queries_are_empty():
    sign = Landmark(1, "pole", "", [10.0, 0.0, 0.0])
    hd_map = HdMapData(landmarks=[sign])
    index = SpatialIndex(hd_map, 3.0)
    assert index.query((0.0, 0.0), 10.0)[1].tolist() == [0]
    assert index.query((0.0, 0.0), 9.999)[1].tolist() == []
    assert index.query((1e6, -1e6), 100.0)[1].tolist() == []


def test_empty_map_and_bad_queries():
    index = SpatialIndex(HdMapData())
    polys, lms = index.query((0.0, 0.0), 100.0)
    assert len(polys) == 0 and len(lms) == 0
    full = SpatialIndex(random_map(np.random.default_rng(5)))
    for centre, radius in (((0.0, 0.0), -1.0), ((float("nan"), 0.0), 1.0), ((0.0, 0.0), float("inf"))):
        with pytest.raises(ValueError):
            full.query(centre, radius)
    with pytest.raises(ValueError):
        SpatialIndex(HdMapData(), 0.0)


@pytest.mark.parametrize("radius", [1e21, 1e30, 1e300, float(np.finfo(float).max)])
def test_huge_radii_return_the_whole_map(radius):
    # The cell range of such a radius does not fit an int64: it is clipped to the grid before the cast.
    hd_map = random_map(np.random.default_rng(6))
    polys, lms = SpatialIndex(hd_map).query((10.0, -20.0), radius)
    assert polys.tolist() == list(range(len(hd_map.polylines)))
    assert lms.tolist() == list(range(len(hd_map.landmarks)))
