"""Lanelet2 OSM -> HdMapData on the real example map (counts, coordinates) and on small hand-made files."""
import collections
import math
import pathlib
import xml.etree.ElementTree as ElementTree

import numpy as np
import pytest

from dkff_localization.hd_map import MapError, load_map
from dkff_localization.hd_map.lanelet2_loader import line_string_centre

REPO = pathlib.Path(__file__).resolve().parents[2]
REAL_MAP = REPO.parent / "shared" / "data" / "lanelet2" / "mapping_example.osm"
ORIGIN = (49.0, 8.4, 0.0)
WGS84_A_M, WGS84_F = 6378137.0, 1.0 / 298.257223563


@pytest.fixture(scope="module")
def real_map_path():
    if not REAL_MAP.is_file():
        pytest.skip(f"real Lanelet2 map absent: {REAL_MAP} (../shared/data is not part of the repository)")
    return str(REAL_MAP)


@pytest.fixture(scope="module")
def lanelet2_map(real_map_path):
    import lanelet2.io
    import lanelet2.projection
    return lanelet2.io.load(real_map_path, lanelet2.projection.UtmProjector(lanelet2.io.Origin(*ORIGIN)))


def utm_by_hand(lat_deg, lon_deg, zone):
    """Transverse Mercator with the Krueger series to n^3 (sub-mm in a UTM zone), k0 = 0.9996, E0 = 500 km."""
    n = WGS84_F / (2.0 - WGS84_F)
    big_a = WGS84_A_M / (1.0 + n) * (1.0 + n ** 2 / 4.0 + n ** 4 / 64.0)
    alpha = (n / 2.0 - 2.0 * n ** 2 / 3.0 + 5.0 * n ** 3 / 16.0, 13.0 * n ** 2 / 48.0 - 3.0 * n ** 3 / 5.0,
             61.0 * n ** 3 / 240.0)
    phi, dlam = math.radians(lat_deg), math.radians(lon_deg - (6.0 * zone - 183.0))
    c = 2.0 * math.sqrt(n) / (1.0 + n)
    t = math.sinh(math.atanh(math.sin(phi)) - c * math.atanh(c * math.sin(phi)))
    xi, eta = math.atan2(t, math.cos(dlam)), math.atanh(math.sin(dlam) / math.sqrt(1.0 + t * t))
    east = 500000.0 + 0.9996 * big_a * (eta + sum(a * math.cos(2 * j * xi) * math.sinh(2 * j * eta)
                                                  for j, a in enumerate(alpha, 1)))
    north = 0.9996 * big_a * (xi + sum(a * math.sin(2 * j * xi) * math.cosh(2 * j * eta)
                                       for j, a in enumerate(alpha, 1)))
    return np.array([east, north])


def enu_by_hand(lat_deg, lon_deg, alt_m, origin):
    """Geodetic -> ECEF -> east/north/up at the origin (exact, no series)."""
    e2 = WGS84_F * (2.0 - WGS84_F)

    def ecef(lat, lon, h):
        phi, lam = math.radians(lat), math.radians(lon)
        big_n = WGS84_A_M / math.sqrt(1.0 - e2 * math.sin(phi) ** 2)
        return np.array([(big_n + h) * math.cos(phi) * math.cos(lam), (big_n + h) * math.cos(phi) * math.sin(lam),
                         (big_n * (1.0 - e2) + h) * math.sin(phi)])
    phi0, lam0 = math.radians(origin[0]), math.radians(origin[1])
    rot = np.array([[-math.sin(lam0), math.cos(lam0), 0.0],
                    [-math.sin(phi0) * math.cos(lam0), -math.sin(phi0) * math.sin(lam0), math.cos(phi0)],
                    [math.cos(phi0) * math.cos(lam0), math.cos(phi0) * math.sin(lam0), math.sin(phi0)]])
    return rot @ (ecef(lat_deg, lon_deg, alt_m) - ecef(*origin))


def raw_way_nodes(path, way_id):
    """(lat, lon, ele) of a way's nodes, read from the XML without lanelet2."""
    root = ElementTree.parse(path).getroot()
    nodes = {}
    for node in root.iter("node"):
        ele = [t.get("v") for t in node.iter("tag") if t.get("k") == "ele"]
        nodes[node.get("id")] = (float(node.get("lat")), float(node.get("lon")), float(ele[0]) if ele else 0.0)
    way = next(w for w in root.iter("way") if w.get("id") == str(way_id))
    return [nodes[nd.get("ref")] for nd in way.iter("nd")]


def attribute(element, key):
    return element.attributes[key] if key in element.attributes else ""


def test_element_counts_and_ids_agree_with_lanelet2(real_map_path, lanelet2_map):
    assert (len(lanelet2_map.lineStringLayer), len(lanelet2_map.pointLayer)) == (1140, 2258)
    expected_polylines, expected_landmarks = collections.Counter(), collections.Counter()
    expected_ids = set()
    for ls in lanelet2_map.lineStringLayer:
        kind = attribute(ls, "type")
        if kind in ("traffic_sign", "traffic_light"):
            expected_landmarks[kind] += 1
        elif kind != "virtual":
            expected_polylines[kind] += 1
        if kind != "virtual":
            expected_ids.add(ls.id)
    for p in lanelet2_map.pointLayer:
        if attribute(p, "type") in ("pole", "post", "traffic_sign", "traffic_light"):
            expected_landmarks[attribute(p, "type")] += 1
            expected_ids.add(p.id)
    hd_map = load_map(real_map_path, "utm", ORIGIN)
    assert collections.Counter(p.type for p in hd_map.polylines) == expected_polylines
    assert collections.Counter(m.type for m in hd_map.landmarks) == expected_landmarks
    assert (len(hd_map.polylines), len(hd_map.landmarks)) == (932, 21)  # 1140 - 21 signs/lights - 187 virtual
    assert {e.id for e in hd_map.polylines} | {e.id for e in hd_map.landmarks} == expected_ids
    virtual = load_map(real_map_path, "utm", ORIGIN, types=["virtual"])
    assert len(virtual.polylines) == 187 and not virtual.landmarks
    stop_lines = load_map(real_map_path, "utm", ORIGIN, types=["stop_line"])
    assert len(stop_lines.polylines) == 28 and {p.type for p in stop_lines.polylines} == {"stop_line"}


def test_a_lane_marking_has_the_right_utm_coordinates(real_map_path, lanelet2_map):
    marking = next(p for p in load_map(real_map_path, "utm", ORIGIN).polylines if p.id == 43558)
    assert (marking.type, marking.subtype, len(marking.points)) == ("line_thin", "dashed", 7)
    direct = np.array([(q.x, q.y, q.z) for q in lanelet2_map.lineStringLayer[43558]])
    np.testing.assert_allclose(marking.points, direct, rtol=0.0, atol=1e-9)
    origin_en = utm_by_hand(ORIGIN[0], ORIGIN[1], zone=32)  # 8.4 E is in zone 32 (6..12 E)
    hand = np.array([utm_by_hand(lat, lon, 32) - origin_en for lat, lon, _ in raw_way_nodes(real_map_path, 43558)])
    np.testing.assert_allclose(marking.points[:, :2], hand, rtol=0.0, atol=1e-6)
    assert 1100.0 < marking.points[0, 0] < 1200.0 and 550.0 < marking.points[0, 1] < 650.0


def test_local_cartesian_matches_a_hand_enu_computation(real_map_path):
    marking = next(p for p in load_map(real_map_path, "local_cartesian", ORIGIN).polylines if p.id == 43558)
    hand = np.array([enu_by_hand(lat, lon, ele, ORIGIN) for lat, lon, ele in raw_way_nodes(real_map_path, 43558)])
    np.testing.assert_allclose(marking.points, hand, rtol=0.0, atol=1e-6)


def test_elevation_follows_the_origin_altitude_convention(real_map_path):
    # Fence 43932 holds node 41116, one of the four points with ele = 3 m.
    for altitude in (0.0, 100.0):
        fence = next(p for p in load_map(real_map_path, "utm", (49.0, 8.4, altitude)).polylines if p.id == 43932)
        raw = raw_way_nodes(real_map_path, 43932)
        np.testing.assert_allclose(fence.points[:, 2], [ele - altitude for _, _, ele in raw], atol=1e-9)
        assert 3.0 - altitude in fence.points[:, 2]


def test_ids_and_coordinates_are_stable_across_loads(real_map_path):
    first, second = load_map(real_map_path, "utm", ORIGIN), load_map(real_map_path, "utm", ORIGIN)
    assert [p.id for p in first.polylines] == [p.id for p in second.polylines]
    assert all(np.array_equal(a.points, b.points) for a, b in zip(first.polylines, second.polylines))
    assert [m.id for m in first.landmarks] == [m.id for m in second.landmarks]


SMALL_OSM = """<?xml version='1.0' encoding='UTF-8'?>
<osm version='0.6' generator='test'>
  <node id='1' lat='49.0010' lon='8.4010'><tag k='ele' v='110.0'/></node>
  <node id='2' lat='49.0010' lon='8.4012'><tag k='ele' v='112.0'/></node>
  <node id='3' lat='49.0020' lon='8.4020'><tag k='type' v='pole'/><tag k='height' v='4.0'/></node>
  <node id='4' lat='49.0030' lon='8.4030'/>
  <node id='{last}' lat='49.0030' lon='8.4031'/>
  <way id='10'><nd ref='1'/><nd ref='2'/><tag k='type' v='traffic_sign'/><tag k='subtype' v='de205'/>
    <tag k='height' v='0.8'/></way>
  <way id='{way}'><nd ref='4'/><nd ref='{last}'/><tag k='type' v='line_thin'/><tag k='subtype' v='solid'/></way>
</osm>
"""


def test_signs_and_poles_become_landmarks_at_their_centre(tmp_path):
    path = tmp_path / "small.osm"
    path.write_text(SMALL_OSM.format(last=5, way=11))
    hd_map = load_map(str(path), "utm", (49.0, 8.4, 100.0))
    assert [(p.id, p.type, p.subtype) for p in hd_map.polylines] == [(11, "line_thin", "solid")]
    pole, sign = hd_map.landmarks  # sorted by id
    assert (sign.id, sign.type, sign.subtype, pole.id, pole.type) == (10, "traffic_sign", "de205", 3, "pole")
    origin_en = utm_by_hand(49.0, 8.4, 32)
    ends = [utm_by_hand(49.0010, lon, 32) - origin_en for lon in (8.4010, 8.4012)]
    # Half way along the bottom edge; z = mean ele - origin altitude + half the sign height.
    np.testing.assert_allclose(sign.position, [*(0.5 * (ends[0] + ends[1])), 111.0 - 100.0 + 0.4], atol=1e-3)
    np.testing.assert_allclose(pole.position, [*(utm_by_hand(49.0020, 8.4020, 32) - origin_en), -100.0 + 2.0],
                               atol=1e-3)


def test_line_string_centre_is_half_the_arc_length():
    centre = line_string_centre(np.array([[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [2.0, 2.0, 2.0]]))
    half = 0.5 * (2.0 + 2.0 * math.sqrt(2.0))
    np.testing.assert_allclose(centre, [2.0, (half - 2.0) / math.sqrt(2.0), (half - 2.0) / math.sqrt(2.0)])
    np.testing.assert_array_equal(line_string_centre(np.array([[1.0, 2.0, 3.0]])), [1.0, 2.0, 3.0])


def test_bad_lanelet2_input_raises_one_line_naming_the_file(tmp_path):
    good = tmp_path / "small.osm"
    good.write_text(SMALL_OSM.format(last=5, way=11))
    truncated = tmp_path / "truncated.osm"
    truncated.write_text(SMALL_OSM.format(last=5, way=11)[:300])
    negative = tmp_path / "negative.osm"
    negative.write_text(SMALL_OSM.format(last=-5, way=-11))
    cases = [(str(tmp_path / "absent.osm"), "utm", ORIGIN, "no such map file"),
             (str(truncated), "utm", ORIGIN, "not a valid Lanelet2 OSM map"),
             (str(good), "mercator", ORIGIN, "unknown projection 'mercator'"),
             (str(good), "utm", None, "needs an origin"),
             (str(good), "utm", (95.0, 8.4, 0.0), "outside the utm domain"),
             (str(negative), "utm", ORIGIN, "polyline id -11 is outside")]
    for path, projection, origin, problem in cases:
        with pytest.raises(MapError) as info:
            load_map(path, projection, origin)
        assert str(info.value).startswith(path + ": ") and problem in str(info.value), str(info.value)
        assert "\n" not in str(info.value)
