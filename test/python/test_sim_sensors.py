"""Simulated vehicle sensors, geodesy, 3D detections, miss/false rates and seed repeatability."""
import os

import numpy as np
import pytest

from dkff_localization.hd_map.model import HdMapData, Landmark
from dkff_localization.sim.detections import LandmarkSensor3D
from dkff_localization.sim.elevation import ElevationProfile
from dkff_localization.sim.frames import vehicle_rotation
from dkff_localization.sim.geodesy import LocalCartesian, MapGeodesy
from dkff_localization.sim.params import ConfigError, Section
from dkff_localization.sim.scenario import Scenario, World
from dkff_localization.sim.sensors import (GRAVITY_MPS2, GpsSensor, ImuSensor, RoadHeightSensor, SteeringSensor,
                                           WheelOdometrySensor)
from dkff_localization.sim.trajectory import RoutePath, Trajectory

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
G = 9.80665


def world_of(traj, landmarks=(), projection="utm"):
    return World(traj, HdMapData(projection, 49.02, 8.43, 110.0, [], list(landmarks)),
                 MapGeodesy(projection, 49.02, 8.43, 110.0))


def make(cls, world, seed=0, **cfg):
    return cls(cls.__name__, Section(cfg, cls.__name__), np.random.default_rng(seed), world)


def circle_traj(radius=25.0, speed=8.0, elevation=None):
    th = np.linspace(0.0, 2 * np.pi, 4000, endpoint=False)
    path = RoutePath(np.column_stack([radius * np.cos(th), radius * np.sin(th)]), closed=True, laps=4,
                     smoothing_m=0.0, elevation=elevation)
    return Trajectory(path, speed_mps=speed, max_lateral_accel_mps2=10.0)


def line_traj(elevation=None, speed=10.0):
    return Trajectory(RoutePath(np.array([[-100.0, 0.0], [600.0, 0.0]]), elevation=elevation), speed_mps=speed)


@pytest.mark.parametrize("projection", ["utm", "local_cartesian"])
def test_gps_round_trip_map_wgs84_map_within_1mm(projection):
    geo = MapGeodesy(projection, 49.02, 8.43, 110.0)
    rng = np.random.default_rng(4)
    for p in rng.uniform([-3000, -3000, -50], [3000, 3000, 80], (50, 3)):
        lat, lon, alt = geo.to_wgs84(p)
        np.testing.assert_allclose(geo.to_map(lat, lon, alt), p, atol=1e-3)
    assert geo.to_wgs84([0.0, 0.0, 0.0]) == pytest.approx((49.02, 8.43, 110.0), abs=1e-9)


def test_local_cartesian_agrees_with_lanelet2():
    from lanelet2.core import GPSPoint
    from lanelet2.io import Origin
    from lanelet2.projection import LocalCartesianProjector
    ours = LocalCartesian(49.02, 8.43, 110.0)
    theirs = LocalCartesianProjector(Origin(49.02, 8.43, 110.0))
    for p in ([1000.0, -2000.0, 30.0], [-4000.0, 500.0, -10.0], [10.0, 20.0, 3.0]):
        lat, lon, alt = ours.reverse(p)
        q = theirs.forward(GPSPoint(lat, lon, alt))
        np.testing.assert_allclose([q.x, q.y, q.z], p, atol=1e-3)
    # 1 km north is about 1/111.2 deg of latitude.
    assert ours.reverse([0.0, 1000.0, 0.0])[0] - 49.02 == pytest.approx(1000.0 / 111200.0, rel=2e-3)


def test_gps_lever_arm_bias_and_outages():
    traj = circle_traj()
    world = world_of(traj)
    gps = make(GpsSensor, world, sigma_horizontal_m=0.0, sigma_vertical_m=0.0, bias_m=[1.0, -2.0, 0.5],
               outages_s=[[3.0, 5.0]], mount={"xyz": [1.0, 0.0, 1.8]})
    s = traj.state(2.0)
    m = gps.measure(2.0, s)
    antenna = s.position + vehicle_rotation(s.yaw, s.alpha) @ [1.0, 0.0, 1.8]
    back = world.geodesy.to_map(m.data["latitude"], m.data["longitude"], m.data["altitude"])
    np.testing.assert_allclose(back, antenna + [1.0, -2.0, 0.5], atol=1e-3)
    assert m.data["altitude"] == pytest.approx(antenna[2] + 0.5 + 110.0, abs=1e-6)   # z = alt - origin alt
    assert gps.measure(3.0, traj.state(3.0)) is None and gps.measure(4.99, traj.state(4.99)) is None
    assert gps.measure(5.0, traj.state(5.0)) is not None


def test_imu_reads_gravity_centripetal_and_grade():
    level = line_traj()
    imu = make(ImuSensor, world_of(level), mount={"xyz": [0.0, 0.0, 0.0]})
    gyro, accel = imu.true_reading(5.0, level.state(5.0))
    np.testing.assert_allclose(gyro, 0.0, atol=1e-12)
    np.testing.assert_allclose(accel, [0.0, 0.0, G], atol=1e-9)
    assert GRAVITY_MPS2 == G
    # Circle: specific force v^2/R to the left, yaw rate v/R about z.
    circ = circle_traj(25.0, 8.0)
    imu = make(ImuSensor, world_of(circ), mount={"xyz": [0.0, 0.0, 0.0]})
    gyro, accel = imu.true_reading(10.0, circ.state(10.0))
    np.testing.assert_allclose(gyro, [0.0, 0.0, 8.0 / 25.0], rtol=1e-3, atol=1e-9)
    np.testing.assert_allclose(accel, [0.0, 64.0 / 25.0, G], rtol=1e-3, atol=1e-6)
    # Lever arm 2 m forward on the circle: the extra centripetal term -w^2 r along x.
    imu = make(ImuSensor, world_of(circ), mount={"xyz": [2.0, 0.0, 0.0]})
    _, accel = imu.true_reading(10.0, circ.state(10.0))
    assert accel[0] == pytest.approx(-(8.0 / 25.0) ** 2 * 2.0, rel=1e-3)
    # Constant 6 % grade: gravity tilts into x; a rotated mount rotates the reading.
    grade = ElevationProfile.from_dict({"alignments": [{"grade0_pct": 6.0}]})
    hill = line_traj(grade)
    a = np.arctan(0.06)
    imu = make(ImuSensor, world_of(hill), mount={"xyz": [0.0, 0.0, 0.0], "rpy": [0.0, 0.0, np.pi / 2]})
    _, accel = imu.true_reading(5.0, hill.state(5.0))
    np.testing.assert_allclose(accel, [0.0, -G * np.sin(a), G * np.cos(a)], atol=1e-6)


def test_wheel_odometry_dead_reckons_the_true_path_without_noise():
    circ = circle_traj(30.0, 10.0)
    odo = make(WheelOdometrySensor, world_of(circ), sigma_speed_mps=0.0, sigma_yaw_rate_radps=0.0)
    for t in np.arange(0.0, 20.0 + 1e-9, 0.02):
        m = odo.measure(t, circ.state(t))
    s0, s1 = circ.state(0.0), circ.state(20.0)
    d_true = vehicle_rotation(s0.yaw, 0.0).T @ (s1.position - s0.position)
    np.testing.assert_allclose(m.data["pose"][:2], d_true[:2], atol=0.02)
    assert m.data["yaw_rate"] == pytest.approx(10.0 / 30.0, rel=1e-3)
    assert m.data["speed"] == pytest.approx(10.0)
    biased = make(WheelOdometrySensor, world_of(circ), sigma_speed_mps=0.0, sigma_yaw_rate_radps=0.0,
                  speed_scale_error=0.01, yaw_rate_bias_radps=0.002)
    m = biased.measure(1.0, circ.state(1.0))
    assert (m.data["speed"], m.data["yaw_rate"]) == pytest.approx((10.1, 10.0 / 30.0 + 0.002), rel=1e-3)


def test_steering_and_road_height():
    circ = circle_traj(20.0, 6.0)
    steer = make(SteeringSensor, world_of(circ), sigma_rad=0.0)
    assert steer.measure(3.0, circ.state(3.0)).data["angle"] == pytest.approx(np.arctan(2.8 / 20.0), rel=1e-4)
    # Constant grade: the road ahead lies in the vehicle's plane, h = 0 (eq 10 has no grade term).
    grade = line_traj(ElevationProfile.from_dict({"alignments": [{"grade0_pct": 7.0}]}))
    rh = make(RoadHeightSensor, world_of(grade), sigma_m=0.0, distance_m=20.0)
    assert rh.measure(4.0, grade.state(4.0)).data["height"] == pytest.approx(0.0, abs=1e-6)
    # Circular sag of curvature c: h = (1 - cos(c d)) / c ~ c d^2 / 2, positive (road ahead higher).
    c = 1.0 / 400.0
    sag = line_traj(ElevationProfile.from_dict({"alignments": [{"grade0_pct": -8.0, "elements": [
        {"grade_pct": 8.0, "curvature": c, "transition_m": 0.0}]}]}))
    rh = make(RoadHeightSensor, world_of(sag), sigma_m=0.0, distance_m=20.0)
    s = sag.state(11.0)       # 110 m driven: about 10 m into the 64 m arc, the point ahead still on it
    assert 5.0 < s.position[0] < 20.0
    assert rh.measure(11.0, s).data["height"] == pytest.approx((1 - np.cos(c * 20.0)) / c, rel=1e-4)
    end = sag.state(sag.end_time_s)
    assert rh.measure(sag.end_time_s, end) is None            # nothing ahead past the route end


def test_lidar_detections_in_sensor_frame_range_and_fov():
    traj = line_traj()
    x0 = -100.0                # base_link at t = 0
    marks = [Landmark(1, "pole", "", [x0 + 30.0, 2.0, 3.0]), Landmark(2, "traffic_sign", "", [x0 - 20.0, 0.0, 2.0]),
             Landmark(3, "pole", "", [x0 + 200.0, 0.0, 2.0]), Landmark(4, "bench", "", [x0 + 15.0, 1.0, 0.5])]
    lidar = make(LandmarkSensor3D, world_of(traj, marks), sigma_m=[0.0, 0.0, 0.0], miss_probability=0.0,
                 false_rate=0.0, mount={"xyz": [1.2, 0.0, 1.9]}, horizontal_fov_deg=180.0)
    dets = lidar.measure(0.0, traj.state(0.0)).data["detections"]
    assert [d["map_id"] for d in dets] == [1]                  # 2 behind (fov), 3 out of range, 4 wrong type
    np.testing.assert_allclose(dets[0]["position"], [30.0 - 1.2, 2.0, 3.0 - 1.9], atol=1e-9)


def _counts(sensor, state, frames):
    kept, false = 0, 0
    for _ in range(frames):
        dets = sensor.measure(0.0, state).data["detections"]
        kept += sum(d["true_id"] != 0 for d in dets)
        false += sum(d["true_id"] == 0 for d in dets)
    return kept, false


def test_miss_and_false_detection_rates():
    traj = line_traj()
    marks = [Landmark(i + 1, "pole", "", [-100.0 + 5.0 + 2.0 * i, 3.0, 1.0]) for i in range(10)]
    lidar = make(LandmarkSensor3D, world_of(traj, marks), miss_probability=0.2, false_rate=0.5)
    frames = 2000
    kept, false = _counts(lidar, traj.state(0.0), frames)
    n = 10 * frames
    assert abs(kept / n - 0.8) < 4.0 * np.sqrt(0.2 * 0.8 / n)       # binomial, 4 sigma
    assert abs(false / frames - 0.5) < 4.0 * np.sqrt(0.5 / frames)   # Poisson mean, 4 sigma
    quiet = make(LandmarkSensor3D, world_of(traj, marks), miss_probability=0.0, false_rate=0.0)
    assert _counts(quiet, traj.state(0.0), 50) == (500, 0)
    random_ids = make(LandmarkSensor3D, world_of(traj, marks), false_rate=3.0, false_detection_map_id="random")
    ids = [d["map_id"] for d in random_ids.measure(0.0, traj.state(0.0)).data["detections"] if d["true_id"] == 0]
    assert ids and all(1 <= i <= 10 for i in ids)


def demo_config(**overrides):
    cfg = {"map": {"file": "maps/demo_town.osm", "base_elevation_file": "maps/demo_town_elevation.yaml"},
           "duration": 3.0}
    cfg.update(overrides)
    return cfg


def _digest(value):
    """Measurement content as nested tuples of floats (camera intrinsics and truth objects left out)."""
    if isinstance(value, dict):
        return tuple((k, _digest(v)) for k, v in sorted(value.items()) if k not in ("camera", "state"))
    if isinstance(value, (list, tuple)):
        return tuple(_digest(v) for v in value)
    if isinstance(value, str) or value is None:
        return value
    return tuple(np.round(np.asarray(value, dtype=float).ravel(), 12))


def _stream(scenario):
    return [(t, m.sensor, _digest(m.data)) for t, m in scenario.events() if m is not None]


def test_seed_repeatability_on_the_demo_town():
    a, b = (_stream(Scenario(demo_config(seed=7), REPO)) for _ in range(2))
    assert a == b and len(a) > 500
    c = _stream(Scenario(demo_config(seed=8), REPO))
    assert [x[:2] for x in a] == [x[:2] for x in c] and a != c
    # Switching the camera off does not change any other sensor's noise.
    no_cam = _stream(Scenario(demo_config(seed=7, sensors={"camera": {"enabled": False}}), REPO))
    assert no_cam == [x for x in a if x[1] != "camera"]


def test_event_stream_rates_order_and_latency():
    sc = Scenario(demo_config(duration=2.0, sensors={"gps": {"latency_s": 0.25}}), REPO)
    times, counts, gps_delay = [], {}, []
    for t, m in sc.events():
        times.append(t)
        if m is not None:
            counts[m.sensor] = counts.get(m.sensor, 0) + 1
            if m.sensor == "gps":
                gps_delay.append(t - m.stamp)
    assert times == sorted(times)
    assert counts["imu"] == 201 and counts["camera"] == 21 and counts["wheel_odometry"] == 101
    assert counts["gps"] == 18 and np.allclose(gps_delay, 0.25)   # fixes stamped after 1.75 s arrive too late


@pytest.mark.parametrize("bad, message", [
    ({"sensors": {"gps": {"rate_hz": -1}}}, "sensors.gps.rate_hz"),
    ({"sensors": {"gps": {"sigma_horizontl_m": 1.0}}}, "sensors.gps.sigma_horizontl_m: unknown"),
    ({"sensors": {"camera": {"lines": {"noise_model": "fancy"}}}}, "sensors.camera.lines.noise_model"),
    ({"sensors": {"lidar": {"miss_probability": 1.5}}}, "sensors.lidar.miss_probability"),
    ({"route": {"start": 1}}, "start lanelet 1"),
    ({"map": {"file": "maps/none.osm"}}, "no such map file")])
def test_bad_parameters_give_one_clear_error(bad, message):
    with pytest.raises((ConfigError, ValueError)) as e:
        Scenario(demo_config(**bad), REPO)
    assert message in str(e.value)


def test_the_shipped_config_is_complete_and_valid():
    import yaml
    with open(os.path.join(REPO, "config", "simulator.yaml")) as f:
        cfg = yaml.safe_load(f)
    cfg["duration"] = 1.0
    sc = Scenario(cfg, REPO)          # unknown keys would raise
    assert {s.name for s in sc.sensors} == {"gps", "wheel_odometry", "imu", "steering", "road_height", "lidar",
                                            "camera", "ground_truth"}
    assert sc.route_closed and not sc.warnings
    frames = {(p, c) for p, c, _ in sc.static_transforms()}
    assert frames == {("base_link", "gps"), ("base_link", "imu"), ("base_link", "lidar"), ("base_link", "camera"),
                      ("camera", "camera_optical")}
