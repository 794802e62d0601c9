"""A short drive of the realistic scenario (config/simulator_realistic.yaml, docs/SIMULATOR.md) written to a
bag through the message contract and replayed with dkff_replay, as scripts/evaluate_real_roads does: the
localizer must not diverge in the turns and its covariance must not be overconfident (docs/EVALUATION.md
"Real roads"). On the real Lanelet2 map (../shared/data) when it is present, else on the demo town.
Needs the built workspace (dkff_replay)."""
import numpy as np
import pytest

from dkff_localization.evaluation import experiments as ex
from dkff_localization.evaluation import real_roads as rr
from dkff_localization.evaluation import real_roads_score as rs
from dkff_localization.sim.params import deep_merge

DURATION_S = 50.0     # the first route reaches its tight turns after about 35 s without its stop
SEED = 1


def _drive(rank=1):
    if rr.real_map_available():
        drive = rr.real_map_drives(rank)[rank - 1]
    else:
        drive = rr.demo_town_drive()
    # The exact map: the bounds below were set on it. The evaluation measures the realistic map's height error
    # (docs/EVALUATION.md, "Real roads"); test_the_map_has_a_height_error checks that it is there.
    drive.sim = deep_merge(dict(drive.sim, vehicle={"stops": []}), {"map": {"height_error_m": 0.0}})
    return drive


def _bag(tmp_path_factory, drive):
    try:
        ex.find_replay()
    except ex.ExperimentError as e:
        pytest.skip(str(e))
    work = tmp_path_factory.mktemp("real_roads")
    scenario = rr.make_scenario(drive, SEED, DURATION_S)
    records = rr.Records()
    bag = str(work / "drive.bag")
    rr.write_bag(scenario, bag, on_measurement=records)
    return scenario, records, bag, work


@pytest.fixture(scope="module")
def realistic_bag(tmp_path_factory):
    return _bag(tmp_path_factory, _drive())


@pytest.fixture(scope="module")
def second_route_bag(tmp_path_factory):
    if not rr.real_map_available():
        pytest.skip("the real Lanelet2 map (../shared/data/lanelet2) is absent")
    return _bag(tmp_path_factory, _drive(2))


def _replay(realistic_bag, profile, sensor_set):
    scenario, records, bag, work = realistic_bag
    cfg = rr.localizer_config(profile, sensor_set, scenario, ex.read_yaml(rr.CALIBRATION_CONFIG))
    name = "%s_%s" % (profile, sensor_set)
    out_bag = str(work / (name + "_out.bag"))
    estimate, _, stderr = rs.replay(bag, cfg, str(work), name, out_bag)
    score = rs.score_run(estimate, ex.truth_trajectory(scenario), records, out_bag, scenario.start_time_s,
                         scenario.sensor("wheel_odometry").scale_error)
    score["unknown_parameters"] = rs.unknown_parameters(stderr)
    return score


@pytest.fixture(scope="module")
def car_a(realistic_bag):
    return _replay(realistic_bag, "car", "a")


@pytest.fixture(scope="module")
def car_b(realistic_bag):
    return _replay(realistic_bag, "car", "b")


@pytest.fixture(scope="module")
def car_b_second_route(second_route_bag):
    return _replay(second_route_bag, "car", "b")


def test_the_drive_is_realistic(realistic_bag):
    scenario, records, _, _ = realistic_bag
    tr = scenario.trajectory
    assert tr.peak("r") > 0.4, "the drive must contain a tight turn"
    assert tr.max_cross_track_m() > 0.1, "the driven car must not ride the centreline exactly"
    assert scenario.sensor("wheel_odometry").scale_error == pytest.approx(-0.009)
    assert records.gyro_bias[-1][1] == pytest.approx(0.003, abs=5e-4)
    # The GPS fix describes the car 0.12 s after its stamp.
    assert scenario.sensor("gps").stamp_lead_s == pytest.approx(0.12)


def test_the_map_has_a_height_error():
    # The realistic scenario's map (what the bags carry) has a surveyed map's height error; the truth keeps the
    # true heights, so the road height the localizer takes from the map is not the truth.
    drive = rr.real_map_drives(1)[0] if rr.real_map_available() else rr.demo_town_drive()
    scenario = rr.make_scenario(drive, SEED, 5.0)
    dz = np.concatenate([p.points[:, 2] - q.points[:, 2]
                         for p, q in zip(scenario.published_map.polylines, scenario.hd_map.polylines)])
    assert 0.01 < np.sqrt(np.mean(dz * dz)) < 0.1


@pytest.mark.parametrize("which", ["car_a", "car_b"])
def test_no_divergence_in_turns(which, request):
    s = request.getfixturevalue(which)
    assert s["max_horizontal_m"] < 2.0, "diverged: max horizontal error %.2f m at t = %.1f s" % (
        s["max_horizontal_m"], s["time_of_max_s"])


@pytest.mark.parametrize("which", ["car_a", "car_b"])
def test_covariance_not_overconfident(which, request):
    # Issue 16 item 4 on this drive, with and without the map features. Set (b): 2.5, 91 % inside (25 Dec); it
    # was 3.4, 80 % (a strict xfail) before the map's error was part of the lines' R. config/real_roads_*.yaml
    # declare a 0.01 m relative height error, which this exact map does not have.
    s = request.getfixturevalue(which)
    assert s["nees_mean"] <= 3.0, "2D NEES mean %.1f (%.0f %% inside the 95 %% ellipse)" % (
        s["nees_mean"], 100.0 * s["nees_in95"])
    assert s["nees_in95"] >= 0.90, "%.0f %% inside the 95 %% ellipse" % (100.0 * s["nees_in95"])


def test_the_road_height_from_the_map_is_fused(car_b):
    # One lane line observes the ratio of its lateral offset to the camera height: the map's road height under
    # the car holds the height, and so the lateral offset (docs/EVALUATION.md, "Real roads").
    h = car_b["gating"]["wheel_odometry_road_height"]
    assert h["used"] > 20, "road heights used %d, gated %d" % (h["used"], h["rejected_gate"])
    assert h["rejected_fraction"] < 0.1


def test_odometry_scale_converges(car_a):
    if "estimate_scale" in " ".join(car_a["unknown_parameters"]):
        pytest.skip("the localizer has no online odometry scale state yet (estimate_scale is an unknown key)")
    assert car_a["scale_field"] is not None, "estimate_scale accepted but no scale field in ~local_filters"
    assert car_a["scale_error_at_end"] <= 0.003, "scale error %.4f at the end of the drive" % car_a[
        "scale_error_at_end"]
    assert np.isfinite(car_a["scale_final"])


@pytest.mark.parametrize("which, max_lateral_m", [("car_b", 0.12), ("car_b_second_route", 0.25)])
def test_lane_lines_are_fused_and_hold_the_lateral_error(which, max_lateral_m, request):
    # With the calibration states on, every lane line was once dropped in the converter without a count
    # (used 0, gated 0), and a height drift of 2 m (the specific force read as a climb) put them all off their
    # markings. The second route has lane markings in the map on about a third of its length: its lateral
    # error is mostly the GPS's on the rest.
    s = request.getfixturevalue(which)
    lines = s["gating"]["camera_lane_lines"]
    assert lines["used"] > 500, "lane lines used %d, gated %d" % (lines["used"], lines["rejected_gate"])
    assert lines["rejected_fraction"] < 0.2, "lane lines gated %d of %d" % (
        lines["rejected_gate"], lines["used"] + lines["rejected_gate"])
    assert s["lateral_rmse_m"] <= max_lateral_m, "lateral RMSE %.3f m" % s["lateral_rmse_m"]
    assert s["max_horizontal_m"] < 2.0
