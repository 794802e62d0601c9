"""The map server node on bad input: exit code != 0 and ONE clear stderr line, no traceback (real roscore)."""
import os
import pathlib
import signal
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
NODE = REPO / "nodes" / "map_server"
GOOD_YAML = "projection: utm\norigin: {latitude: 49.0, longitude: 8.4}\n" \
            "polylines: [{id: 1, type: line_thin, points: [[0, 0, 0], [1, 0, 0]]}]\n"


@pytest.fixture(scope="module")
def maps(tmp_path_factory):
    d = tmp_path_factory.mktemp("maps")
    (d / "malformed.osm").write_text("<?xml version='1.0'?>\n<osm version='0.6'>\n  <node id='1' lat='49.0")
    (d / "malformed.yaml").write_text("projection: utm\npolylines: [{id: 1, points: [[0, 0, 0]\n")
    (d / "good.yaml").write_text(GOOD_YAML)
    (d / "good.osm").write_text("<?xml version='1.0'?>\n<osm version='0.6'>\n"
                                "  <node id='1' lat='49.001' lon='8.401'/><node id='2' lat='49.001' lon='8.402'/>\n"
                                "  <way id='3'><nd ref='1'/><nd ref='2'/><tag k='type' v='line_thin'/></way>\n"
                                "</osm>\n")
    (d / "empty.yaml").write_text("projection: local_cartesian\norigin: {latitude: 48.0, longitude: 11.0}\n")
    return d


ORIGIN = ["_origin_latitude:=49.0", "_origin_longitude:=8.4"]
BAD_INPUTS = {
    "missing_file": (lambda d: str(d / "absent.osm"), ORIGIN, "no such map file"),
    "malformed_osm": (lambda d: str(d / "malformed.osm"), ORIGIN, "not a valid Lanelet2 OSM map"),
    "malformed_yaml": (lambda d: str(d / "malformed.yaml"), [], "malformed YAML at line 3"),
    "unknown_projection_yaml": (lambda d: str(d / "good.yaml"), ["_projection:=mercator"],
                                "unknown projection 'mercator'"),
    "unknown_projection_osm": (lambda d: str(d / "good.osm"), ORIGIN + ["_projection:=gauss_krueger"],
                               "unknown projection 'gauss_krueger'"),
    "osm_without_origin": (lambda d: str(d / "good.osm"), [], "needs an origin"),
    "half_an_origin": (lambda d: str(d / "good.yaml"), ["_origin_latitude:=49.0"], "must be given together"),
    "types_not_a_list": (lambda d: str(d / "good.yaml"), ["_types:={a: 1}"], "must be a list of type names"),
    "no_map_file": (lambda d: None, [], "~map_file: required parameter not set"),
}


def run_node(env, name, args, timeout_s=60):
    return subprocess.run(["/usr/bin/python3", str(NODE), f"__name:={name}", f"__ns:=/{name}"] + args, env=env,
                          capture_output=True, text=True, timeout=timeout_s)


@pytest.mark.parametrize("case", sorted(BAD_INPUTS))
def test_bad_input_exits_non_zero_with_one_clear_line(ros_env, maps, case):
    make_path, args, problem = BAD_INPUTS[case]
    path = make_path(maps)
    result = run_node(ros_env, case, ([f"_map_file:={path}"] if path else []) + args)
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert result.returncode != 0, result.stderr
    assert "Traceback" not in result.stderr and len(lines) == 1, result.stderr
    assert "[FATAL]" in lines[0] and problem in lines[0], lines[0]
    if path:
        assert path in lines[0]


def test_empty_map_is_served_empty_with_a_warning(ros_env, maps):
    name = "empty_case"
    node = subprocess.Popen(["/usr/bin/python3", str(NODE), f"__name:={name}", f"__ns:=/{name}",
                             f"_map_file:={maps / 'empty.yaml'}"], env=ros_env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        echo = subprocess.run(["rostopic", "echo", "-n", "1", f"/{name}/map"], env=ros_env, capture_output=True,
                              text=True, timeout=60)
        assert node.poll() is None, "the server must keep running with an empty map"
        assert "polylines: []" in echo.stdout and "landmarks: []" in echo.stdout, echo.stdout + echo.stderr
        assert 'projection: "local_cartesian"' in echo.stdout
    finally:
        os.killpg(node.pid, signal.SIGINT)
        _, stderr = node.communicate(timeout=30)
    assert "map is empty" in stderr and "Traceback" not in stderr, stderr


def test_parameters_accept_launch_style_values():
    from dkff_localization.hd_map.server import load_args_from_params
    path, kwargs, frame_id, cell = load_args_from_params({
        "map_file": "/m.osm", "projection": "", "origin_latitude": "49.0", "origin_longitude": 8.4,
        "origin_altitude": "", "types": "line_thin, stop_line", "frame_id": ""})
    assert (path, frame_id, cell) == ("/m.osm", "map", 25.0)
    assert kwargs["projection"] is None and kwargs["origin"] == (49.0, 8.4, 0.0)
    assert kwargs["types"] == ["line_thin", "stop_line"] and kwargs["elevation"] is None
    _, kwargs, frame_id, cell = load_args_from_params({"map_file": "/m.yaml", "types": [], "frame_id": "world",
                                                       "index_cell_size": 10})
    assert kwargs["origin"] is None and kwargs["types"] == [] and (frame_id, cell) == ("world", 10.0)
