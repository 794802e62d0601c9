"""The package's YAML map format: writer/loader round trip, overrides, filtering, and clear load errors."""
import numpy as np
import pytest

from dkff_localization.hd_map import HdMapData, Landmark, MapError, Polyline, load_map, load_yaml, save_yaml

HAND_MADE = """\
projection: local_cartesian
origin: {latitude: 48.1, longitude: 11.5, altitude: 520.0}
polylines:
  - {id: 1001, type: line_thin, subtype: dashed, points: [[0, 0, 0], [10.5, 0, 0.25]]}
  - {id: 1002, type: virtual, points: [[0, 3, 0], [10, 3, 0]]}
  - {id: 1003, type: stop_line, subtype: "", points: [[10, -2, 0], [10, 2, 0]]}
landmarks:
  - {id: 5001, type: traffic_sign, subtype: 30, position: [12, 4, 2.5]}
"""


def write(tmp_path, text, name="map.yaml"):
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def test_hand_made_map_loads_with_types_units_and_defaults(tmp_path):
    hd_map = load_yaml(write(tmp_path, HAND_MADE))
    assert (hd_map.projection, hd_map.origin_latitude, hd_map.origin_longitude, hd_map.origin_altitude) == \
        ("local_cartesian", 48.1, 11.5, 520.0)
    assert [(p.id, p.type, p.subtype) for p in hd_map.polylines] == \
        [(1001, "line_thin", "dashed"), (1002, "virtual", ""), (1003, "stop_line", "")]
    np.testing.assert_array_equal(hd_map.polylines[0].points, [[0, 0, 0], [10.5, 0, 0.25]])
    sign = hd_map.landmarks[0]
    assert (sign.id, sign.type, sign.subtype) == (5001, "traffic_sign", "30")  # a numeric subtype stays text
    np.testing.assert_array_equal(sign.position, [12, 4, 2.5])


def test_load_map_filters_types_and_hides_virtual_lines_by_default(tmp_path):
    path = write(tmp_path, HAND_MADE)
    assert [p.id for p in load_map(path).polylines] == [1001, 1003]
    only = load_map(path, types=["virtual", "traffic_sign"])
    assert [p.id for p in only.polylines] == [1002] and [m.id for m in only.landmarks] == [5001]
    assert load_map(path, types=["stop_line"]).landmarks == []


def test_parameters_override_the_files_projection_and_origin(tmp_path):
    hd_map = load_map(write(tmp_path, HAND_MADE), projection="utm", origin=(49.0, 8.4, 0.0))
    assert (hd_map.projection, hd_map.origin_latitude, hd_map.origin_longitude) == ("utm", 49.0, 8.4)


def test_elevation_is_added_to_every_point(tmp_path):
    hd_map = load_map(write(tmp_path, HAND_MADE), elevation=lambda x, y: 0.1 * x + 0.01 * y)
    np.testing.assert_allclose(hd_map.polylines[0].points[:, 2], [0.0, 1.05 + 0.25])
    np.testing.assert_allclose(hd_map.landmarks[0].position, [12, 4, 2.5 + 1.2 + 0.04])
    with pytest.raises(MapError, match="elevation"):
        load_map(write(tmp_path, HAND_MADE), elevation=lambda x, y: np.full_like(x, np.nan))


def test_writer_round_trip_is_exact(tmp_path):
    rng = np.random.default_rng(7)
    polylines = [Polyline(2 ** 64 - 1, "line_thick", "solid_dashed", rng.normal(0, 1e4, (50, 3))),
                 Polyline(0, "symbol", "30", [[1e-5, -1e-300, 1e20]]),
                 Polyline(17, "curbstone", "höhe: \"a\", [b]", rng.normal(0, 1, (3, 3)))]
    landmarks = [Landmark(3, "traffic_light", "red_yellow_green", rng.normal(0, 100, 3))]
    original = HdMapData("utm", 49.0, 8.4, 112.25, polylines, landmarks)
    path = str(tmp_path / "out.yaml")
    save_yaml(original, path)
    loaded = load_yaml(path)
    assert (loaded.projection, loaded.origin_latitude, loaded.origin_longitude, loaded.origin_altitude) == \
        ("utm", 49.0, 8.4, 112.25)
    assert [(p.id, p.type, p.subtype) for p in loaded.polylines] == [(p.id, p.type, p.subtype) for p in polylines]
    for a, b in zip(loaded.polylines, polylines):
        np.testing.assert_array_equal(a.points, b.points)  # bit-exact floats
    assert (loaded.landmarks[0].id, loaded.landmarks[0].subtype) == (3, "red_yellow_green")
    np.testing.assert_array_equal(loaded.landmarks[0].position, landmarks[0].position)


def test_empty_map_round_trips(tmp_path):
    path = str(tmp_path / "empty.yaml")
    save_yaml(HdMapData("local_cartesian", 1.0, 2.0, 3.0), path)
    loaded = load_map(path)
    assert loaded.is_empty() and loaded.projection == "local_cartesian"


def test_writer_refuses_non_finite_points(tmp_path):
    bad = HdMapData(polylines=[Polyline(1, "line_thin", "", [[0, 0, float("nan")]])])
    with pytest.raises(MapError, match="non-finite"):
        save_yaml(bad, str(tmp_path / "bad.yaml"))


BAD_MAPS = {
    "malformed": ("projection: utm\npolylines: [{id: 1, points: [[0, 0, 0]\n", "malformed YAML at line"),
    "top_level_list": ("- 1\n- 2\n", "top level must be a mapping"),
    "no_projection": ("origin: {latitude: 1, longitude: 2}\n", "no 'projection'"),
    "unknown_projection": ("projection: mercator\norigin: {latitude: 1, longitude: 2}\n",
                           "unknown projection 'mercator'"),
    "no_origin": ("projection: utm\n", "no 'origin'"),
    "origin_out_of_range": ("projection: utm\norigin: {latitude: 89, longitude: 2}\n", "outside the utm domain"),
    "two_d_points": ("projection: utm\norigin: {latitude: 1, longitude: 2}\n"
                     "polylines: [{id: 1, type: a, points: [[0, 0], [1, 1]]}]\n", "polyline 1 coordinates must"),
    "no_points": ("projection: utm\norigin: {latitude: 1, longitude: 2}\n"
                  "polylines: [{id: 1, type: a, points: []}]\n", "polyline 1 coordinates must"),
    "nan_point": ("projection: utm\norigin: {latitude: 1, longitude: 2}\n"
                  "polylines: [{id: 1, type: a, points: [[0, .nan, 0]]}]\n", "non-finite"),
    "text_point": ("projection: utm\norigin: {latitude: 1, longitude: 2}\n"
                   "landmarks: [{id: 1, type: a, position: [0, x, 0]}]\n", "non-numeric"),
    "duplicate_id": ("projection: utm\norigin: {latitude: 1, longitude: 2}\n"
                     "landmarks: [{id: 1, type: a, position: [0, 0, 0]}, {id: 1, type: b, position: [1, 0, 0]}]\n",
                     "duplicate landmark id 1"),
    "negative_id": ("projection: utm\norigin: {latitude: 1, longitude: 2}\n"
                    "landmarks: [{id: -4, type: a, position: [0, 0, 0]}]\n", "id -4 is not an integer"),
    "no_type": ("projection: utm\norigin: {latitude: 1, longitude: 2}\n"
                "polylines: [{id: 3, points: [[0, 0, 0]]}]\n", "polyline 3 has no 'type'"),
    "polylines_not_list": ("projection: utm\norigin: {latitude: 1, longitude: 2}\npolylines: 5\n",
                           "'polylines' must be a list"),
}


@pytest.mark.parametrize("name", sorted(BAD_MAPS))
def test_bad_yaml_maps_raise_one_line_naming_file_and_problem(tmp_path, name):
    text, problem = BAD_MAPS[name]
    path = write(tmp_path, text, name + ".yaml")
    with pytest.raises(MapError) as info:
        load_map(path)
    message = str(info.value)
    assert message.startswith(path + ": ") and problem in message and "\n" not in message


def test_missing_file_and_unknown_extension(tmp_path):
    with pytest.raises(MapError, match="no such map file"):
        load_map(str(tmp_path / "absent.yaml"))
    with pytest.raises(MapError, match=r"unknown map format '\.json'"):
        load_map(write(tmp_path, "{}", "map.json"))
    with pytest.raises(MapError, match="types must be a list"):
        load_map(write(tmp_path, HAND_MADE), types="line_thin")


HILL = {"alignments": [{"direction_deg": 0.0, "start_m": 2.0, "z0_m": 0.0, "grade0_pct": 0.0,
                        "elements": [{"grade_pct": 6.0, "curvature": 0.01, "transition_m": 2.0}]}]}


def test_elevation_parameter_builds_the_simulators_profile(tmp_path):
    elevation = pytest.importorskip("dkff_localization.sim.elevation",
                                    reason="the simulator's elevation module is not in this tree")
    from dkff_localization.hd_map import elevation_from_dict
    height = elevation_from_dict(HILL, "test")
    hd_map = load_map(write(tmp_path, HAND_MADE), elevation=height)
    profile = elevation.ElevationProfile.from_dict(HILL)
    xy = hd_map.polylines[0].points[:, :2]
    np.testing.assert_allclose(hd_map.polylines[0].points[:, 2], [0.0, 0.25] + profile.height(xy[:, 0], xy[:, 1]))
    assert hd_map.polylines[0].points[1, 2] > 0.25 + 0.1  # 10.5 m along x is on the hill
    with pytest.raises(MapError, match="invalid elevation profile"):
        elevation_from_dict({"alignments": [{"elements": [{"length_m": -1.0}]}]}, "test")
    with pytest.raises(MapError, match="must be a dict"):
        elevation_from_dict([1, 2], "test")
