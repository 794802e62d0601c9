"""True vehicle motion (dkff_localization.sim.trajectory) on closed-form paths, and routes from lanelet2."""
import os

import numpy as np
import pytest

from dkff_localization.sim.elevation import ElevationProfile
from dkff_localization.sim.trajectory import RoutePath, Trajectory, TrajectoryError

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
L_M = 2.8


def circle(radius, n=4000):
    th = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    return np.column_stack([radius * np.cos(th), radius * np.sin(th)])


def test_straight_line_at_constant_speed():
    path = RoutePath(np.array([[0.0, 0.0], [100.0, 0.0], [400.0, 0.0]]), smoothing_m=1.0)
    traj = Trajectory(path, wheelbase_m=L_M, speed_mps=10.0)
    for t in (0.0, 5.0, 17.3):
        s = traj.state(t)
        np.testing.assert_allclose(s.position, [10.0 * t, 0.0, 0.0], atol=1e-9)
        assert (s.speed, s.accel, s.yaw, s.yaw_rate, s.steering, s.alpha) == pytest.approx((10, 0, 0, 0, 0, 0), abs=1e-9)
    # It brakes to a stop at the route end (decel 2 m/s^2) and stays there.
    end = traj.state(traj.end_time_s + 5.0)
    assert end.speed == 0.0 and end.position[0] == pytest.approx(400.0, abs=1e-6)
    assert traj.state(traj.end_time_s - 1.0).speed == pytest.approx(2.0, abs=1e-6)


@pytest.mark.parametrize("radius", [15.0, 40.0])
def test_constant_radius_circle_yaw_rate_and_steering(radius):
    path = RoutePath(circle(radius), closed=True, laps=3, smoothing_m=0.0)
    traj = Trajectory(path, wheelbase_m=L_M, speed_mps=6.0, max_lateral_accel_mps2=10.0)
    for t in (5.0, 20.0, 33.3):
        s = traj.state(t)
        assert s.speed == pytest.approx(6.0, abs=1e-9)
        assert s.yaw_rate == pytest.approx(6.0 / radius, rel=5e-4)          # v / R
        assert s.steering == pytest.approx(np.arctan(L_M / radius), rel=5e-4)   # atan(L / R)
        assert np.hypot(*s.position[:2]) == pytest.approx(radius, abs=1e-3)
        # Heading is tangent to the circle (counter-clockwise).
        tangent = np.arctan2(s.position[1], s.position[0]) + 0.5 * np.pi
        assert np.cos(s.yaw - tangent) == pytest.approx(1.0, abs=1e-8)


def test_curves_are_driven_slower_and_speed_changes_apply():
    straight = np.column_stack([np.linspace(-200, 0, 50), np.zeros(50)])
    arc = np.array([[20 * np.sin(a), 20 - 20 * np.cos(a)] for a in np.linspace(0, np.pi / 2, 60)[1:]])
    up = np.column_stack([np.full(50, 20.0), np.linspace(21, 300, 50)])
    path = RoutePath(np.vstack([straight, arc, up]), smoothing_m=1.0)
    traj = Trajectory(path, speed_mps=15.0, max_lateral_accel_mps2=2.0, accel_mps2=1.0, decel_mps2=2.0,
                      speed_changes=[{"at_m": 400.0, "speed_mps": 8.0}])
    t = np.arange(0.0, traj.end_time_s, 0.05)
    states = [traj.state(x) for x in t]
    v = np.array([s.speed for s in states])
    kappa = np.array([s.kappa for s in states])
    assert np.all(np.abs(kappa) * v**2 <= 2.0 * (1.0 + 1e-3))   # (limit holds at the 0.25 m table samples)
    assert np.min(v[np.abs(kappa) > 0.045]) == pytest.approx(np.sqrt(2.0 * 20.0), rel=0.03)
    a = np.diff(v) / np.diff(t)
    assert np.max(a) <= 1.0 + 1e-6 and np.min(a) >= -2.0 - 1e-6
    d = np.array([s.distance for s in states])
    assert np.max(v[(d > 420.0) & (d < 450.0)]) == pytest.approx(8.0, abs=1e-6)
    assert np.max(v[(d > 250.0) & (d < 390.0)]) == pytest.approx(15.0, abs=1e-6)


def test_state_is_self_consistent_on_a_hilly_curved_route():
    profile = ElevationProfile.from_dict({"alignments": [{"direction_deg": 20.0, "start_m": 10.0, "elements": [
        {"grade_pct": 7.0, "curvature": 0.004, "transition_m": 8.0},
        {"grade_pct": -6.0, "curvature": 0.004, "transition_m": 8.0},
        {"grade_pct": 0.0, "curvature": 0.004, "transition_m": 8.0}]}]})
    th = np.linspace(0.0, 1.5 * np.pi, 400)
    pts = np.column_stack([60 * np.cos(th) + 0.2 * 60 * th, 60 * np.sin(th)])
    traj = Trajectory(RoutePath(pts, elevation=profile), speed_mps=9.0, max_lateral_accel_mps2=3.0)
    dt = 0.002
    t = np.arange(1.0, 25.0, dt)
    states = [traj.state(x) for x in t]
    pos = np.array([s.position for s in states])
    vel = np.array([s.velocity for s in states])
    # Position integrates the map-frame velocity (v cos(alpha) horizontal, v sin(alpha) vertical).
    integrated = pos[0] + np.concatenate([np.zeros((1, 3)), np.cumsum(0.5 * (vel[1:] + vel[:-1]) * dt, axis=0)])
    assert np.max(np.linalg.norm(integrated - pos, axis=1)) < 0.02
    # Heading integrates the yaw rate, climb angle the alpha rate; z follows the height field.
    yaw = np.array([s.yaw for s in states])
    yaw_int = yaw[0] + np.concatenate([[0.0], np.cumsum(0.5 * np.diff(t) * (np.array([s.yaw_rate for s in states])[1:]
                                                                          + np.array([s.yaw_rate for s in states])[:-1]))])
    assert np.max(np.abs(yaw_int - yaw)) < 2e-3
    alpha = np.array([s.alpha for s in states])
    rate = np.array([s.alpha_rate for s in states])
    alpha_int = alpha[0] + np.concatenate([[0.0], np.cumsum(0.5 * dt * (rate[1:] + rate[:-1]))])
    assert np.max(np.abs(alpha_int - alpha)) < 2e-4
    np.testing.assert_allclose(pos[:, 2], profile.height(pos[:, 0], pos[:, 1]), atol=1e-4)
    assert np.max(np.abs(alpha)) > np.arctan(0.06)    # the route really climbs


def test_pitch_rate_on_a_vertical_arc_is_curvature_times_speed():
    c = 1.0 / 400.0
    profile = ElevationProfile.from_dict({"alignments": [{"grade0_pct": -5.0, "elements": [
        {"grade_pct": 5.0, "curvature": c, "transition_m": 0.0}]}]})
    traj = Trajectory(RoutePath(np.array([[-50.0, 0.0], [200.0, 0.0]]), elevation=profile), speed_mps=12.0)
    s = traj.state((50.0 + 20.0) / 12.0)     # in the middle of the 40 m sag
    assert s.alpha_rate == pytest.approx(c * 12.0, rel=2e-3)
    assert s.yaw_rate == pytest.approx(0.0, abs=1e-12)


def test_bad_routes_raise():
    with pytest.raises(TrajectoryError):
        RoutePath(np.array([[0.0, 0.0], [0.0, 0.0]]))
    with pytest.raises(TrajectoryError):
        RoutePath(np.array([[0.0, np.nan], [1.0, 0.0]]))
    with pytest.raises(TrajectoryError):
        Trajectory(RoutePath(np.array([[0.0, 0.0], [10.0, 0.0]])), speed_mps=-1.0)


def test_demo_town_route_from_lanelet2_routing():
    from dkff_localization.sim.route import load_lanelet_map, plan_route, route_polyline, routing_graph
    from dkff_localization.sim.town import ORIGIN
    lmap, z_offset = load_lanelet_map(os.path.join(REPO, "maps", "demo_town.osm"), "utm", ORIGIN)
    route, closed = plan_route(lmap)
    assert closed and len(route) > 10
    graph = routing_graph(lmap)
    for a, b in zip(route, route[1:] + route[:1]):      # a loop: every lanelet is followed by the next
        assert b.id in [f.id for f in graph.following(a, False)]
    poly = route_polyline(route, z_offset)
    gaps = np.linalg.norm(np.diff(poly[:, :2], axis=0), axis=1)
    assert np.max(gaps) < 6.0 and np.linalg.norm(poly[-1, :2] - poly[0, :2]) < 6.0
    fixed, fixed_closed = plan_route(lmap, route[0].id, route[len(route) // 2].id, loop=False)
    assert not fixed_closed and fixed[0].id == route[0].id and fixed[-1].id == route[len(route) // 2].id


def test_real_map_with_added_hills_applies_them_to_road_and_map():
    real = os.path.join(REPO, "..", "shared", "data", "lanelet2", "mapping_example.osm")
    if not os.path.isfile(real):
        pytest.skip(f"real Lanelet2 map not found at {real} (../shared/data is not checked out)")
    from dkff_localization.hd_map.loader import load_map
    from dkff_localization.sim.scenario import Scenario
    hills = {"alignments": [{"direction_deg": 10.0, "start_m": 1800.0, "elements": [
        {"grade_pct": 6.0, "curvature": 0.0025, "transition_m": 10.0}, {"length_m": 40.0},
        {"grade_pct": 0.0, "curvature": 0.0025, "transition_m": 10.0}]}]}
    sc = Scenario({"map": {"file": real, "origin": {"latitude": 49.0, "longitude": 8.4}, "base_elevation_file": ""},
                   "elevation": hills, "duration": 5.0})
    profile = ElevationProfile.from_dict(hills)
    flat = load_map(real, "utm", (49.0, 8.4, 0.0))
    for a, b in zip(flat.landmarks, sc.hd_map.landmarks):       # the map it observes has the hills added
        assert b.position[2] - a.position[2] == pytest.approx(float(profile.height(*a.position[:2])), abs=1e-9)
    on_route = [sc.trajectory.state(t) for t in np.arange(0.0, 5.0, 0.5)]
    for s in on_route:                                         # and so does the road (the map is flat there)
        assert s.position[2] == pytest.approx(float(profile.height(*s.position[:2])), abs=1e-3)
    assert max(s.position[2] for s in on_route) > 1.0 and sc.route_length_m > 300.0
