"""The synthetic demo town: regenerating gives the committed files, and the map is what the demo needs."""
import collections
import filecmp
import os

import numpy as np
import pytest

from dkff_localization.hd_map.loader import load_map
from dkff_localization.sim.elevation import ElevationProfile
from dkff_localization.sim.town import ORIGIN, town_elevation, write_town

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
MAPS = os.path.join(REPO, "maps")
NAMES = ("demo_town.osm", "demo_town.yaml", "demo_town_elevation.yaml")


def test_regenerating_gives_the_committed_files(tmp_path):
    write_town(*(tmp_path / n for n in NAMES))
    for n in NAMES:
        assert filecmp.cmp(tmp_path / n, os.path.join(MAPS, n), shallow=False), \
            f"maps/{n} is stale: run scripts/make_demo_town"
    assert os.path.getsize(os.path.join(MAPS, "demo_town.osm")) < 1_000_000


@pytest.fixture(scope="module")
def town():
    return load_map(os.path.join(MAPS, "demo_town.osm"), "utm", ORIGIN)


def test_town_has_every_kind_of_element(town):
    kinds = collections.Counter((p.type, p.subtype) for p in town.polylines)
    assert kinds[("line_thin", "dashed")] >= 12 and kinds[("line_thin", "solid")] >= 24
    assert kinds[("curbstone", "high")] >= 24 and kinds[("stop_line", "")] >= 16
    marks = collections.Counter(m.type for m in town.landmarks)
    assert marks["traffic_light"] == 4 and marks["traffic_sign"] >= 30 and marks["pole"] >= 30
    assert {m.subtype for m in town.landmarks if m.type == "traffic_sign"} >= {"de206", "de306", "de274", "de103"}
    xy = np.vstack([p.points[:, :2] for p in town.polylines])
    assert np.ptp(xy[:, 0]) > 300 and np.ptp(xy[:, 1]) > 240         # a grid of 2 x 2 blocks


def test_town_heights_follow_the_profile_within_limits(town):
    profile = ElevationProfile.from_dict(town_elevation())
    pts = np.vstack([p.points for p in town.polylines])
    np.testing.assert_allclose(pts[:, 2], profile.height(pts[:, 0], pts[:, 1]), atol=2e-6)
    assert np.ptp(pts[:, 2]) > 5.0                                   # real hills
    # Lanes have no cross slope: the height field is flat across every street.
    across = np.linspace(-6.0, 6.0, 200)        # the width of a street with its sidewalks
    along = np.linspace(0.0, 300.0, 200)
    for x in (0.0, 150.0, 300.0):                # north-south streets: no slope along x
        assert np.max(np.abs(profile.gradient(x + across, along * 0.8)[:, 0])) < 1e-9
    for y in (0.0, 120.0, 240.0):                # east-west streets: no slope along y
        assert np.max(np.abs(profile.gradient(along, y + across)[:, 1])) < 1e-9
    # Landmarks stand above the road: signs ~2.3 m, lights ~4 m, pole centres 3 m.
    for m in town.landmarks:
        above = m.position[2] - profile.height(m.position[0], m.position[1])
        assert {"traffic_sign": 2.3, "traffic_light": 3.95, "pole": 3.0}[m.type] == pytest.approx(float(above), abs=1e-5)


def test_yaml_and_osm_hold_the_same_elements(town):
    from_yaml = load_map(os.path.join(MAPS, "demo_town.yaml"))
    assert (from_yaml.projection, from_yaml.origin_latitude, from_yaml.origin_longitude) == ("utm", 49.02, 8.43)
    assert [p.id for p in from_yaml.polylines] == [p.id for p in town.polylines]
    assert [m.id for m in from_yaml.landmarks] == [m.id for m in town.landmarks]
    for a, b in zip(from_yaml.polylines, town.polylines):
        np.testing.assert_allclose(a.points, b.points, atol=1e-9)


def test_town_lanelets_are_proper_and_routable():
    import lanelet2
    from dkff_localization.sim.route import load_lanelet_map, routing_graph
    lmap, _ = load_lanelet_map(os.path.join(MAPS, "demo_town.osm"), "utm", ORIGIN)
    lanelets = list(lmap.laneletLayer)
    assert len(lanelets) >= 60
    graph = routing_graph(lmap)
    assert not graph.checkValidity()     # lanelet2's own consistency check of the routing graph
    for ll in lanelets:
        assert len(ll.leftBound) >= 2 and len(ll.rightBound) >= 2
        width = np.linalg.norm(np.array([ll.leftBound[0].x - ll.rightBound[0].x, ll.leftBound[0].y - ll.rightBound[0].y]))
        assert width == pytest.approx(3.5, abs=1e-3)
        assert graph.following(ll, False), f"lanelet {ll.id} is a dead end"
    # Every lanelet can reach every other one (a connected street grid).
    first = min(lanelets, key=lambda ll: ll.id)
    assert len(graph.reachableSet(first, 1e12, 0, False)) == len(lanelets)
    assert len(lmap.regulatoryElementLayer) == 4 and lanelet2 is not None
