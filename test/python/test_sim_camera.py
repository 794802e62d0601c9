"""Simulated camera: pinhole projection and Hesse lines against hand-computed cases, noise and clipping."""
import numpy as np
import pytest

from dkff_localization.hd_map.model import HdMapData, Landmark, Polyline
from dkff_localization.sim.camera import (CameraSensor, PinholeCamera, clip_segment_to_box, hesse_from_points,
                                          normalize_hesse)
from dkff_localization.sim.params import Section
from dkff_localization.sim.scenario import World
from dkff_localization.sim.trajectory import RoutePath, Trajectory

CX, CY = 640.0, 360.0


def straight_world(landmarks=(), polylines=()):
    traj = Trajectory(RoutePath(np.array([[0.0, 0.0], [500.0, 0.0]])), speed_mps=10.0)
    return World(traj, HdMapData("utm", 49.0, 8.4, 0.0, list(polylines), list(landmarks)), None)


def camera(world, **overrides):
    cfg = {"mount": {"xyz": [1.5, 0.0, 1.4], "rpy": [0.0, 0.05, 0.0]}, "cx": CX, "cy": CY}
    for key in ("points", "lines"):
        cfg[key] = {"miss_probability": 0.0, "false_rate": 0.0, **overrides.pop(key, {})}
    cfg.update(overrides)
    return CameraSensor("camera", Section(cfg, "camera"), np.random.default_rng(0), world)


def test_projection_hand_computed():
    cam = PinholeCamera(1280, 720, 1000.0, 1000.0, CX, CY)
    np.testing.assert_allclose(cam.project([0.0, 0.0, 7.0]), [[CX, CY]])                # on the optical axis
    np.testing.assert_allclose(cam.project([1.0, 0.5, 10.0]), [[CX + 100.0, CY + 50.0]])   # u = cx + fx X/Z
    np.testing.assert_allclose(cam.project([-2.0, -1.0, 4.0]), [[CX - 500.0, CY - 250.0]])
    assert PinholeCamera().cx == 640.0 and PinholeCamera().cy == 360.0


def test_landmark_on_the_optical_axis_appears_at_the_principal_point():
    world = straight_world()
    sensor = camera(world)
    state = world.trajectory.state(2.0)
    on_axis = sensor.pose(state).apply([0.0, 0.0, 25.0])       # 25 m along camera_optical z
    off_axis = sensor.pose(state).apply([2.0, -1.0, 20.0])
    world.hd_map.landmarks = [Landmark(7, "traffic_sign", "de206", on_axis), Landmark(8, "pole", "", off_axis)]
    sensor = camera(world, points={"sigma_px": 0.0})
    m = sensor.measure(2.0, state)
    by_id = {p["map_id"]: p["uv"] for p in m.data["points"]}
    np.testing.assert_allclose(by_id[7], [CX, CY], atol=1e-9)
    np.testing.assert_allclose(by_id[8], [CX + 100.0, CY - 50.0], atol=1e-9)
    assert m.frame_id == "camera_optical"


def test_camera_tilt_and_axes():
    # Tilted down by 0.05 rad: a ground point straight ahead at the horizon-distance appears below cy.
    world = straight_world()
    sensor = camera(world, points={"sigma_px": 0.0})
    state = world.trajectory.state(0.0)
    far_ahead = state.position + np.array([1.5 + 70.0, 0.0, 1.4])        # level with the camera
    left = state.position + np.array([21.5, 3.0, 1.4])
    world.hd_map.landmarks = [Landmark(1, "pole", "", far_ahead), Landmark(2, "pole", "", left)]
    sensor = camera(world, points={"sigma_px": 0.0})
    uv = {p["map_id"]: p["uv"] for p in sensor.measure(0.0, state).data["points"]}
    assert uv[1][1] == pytest.approx(CY - 1000.0 * np.tan(0.05), abs=0.1)   # horizon above the centre
    assert uv[2][0] < CX                                                   # left of the car = left in the image


def test_hesse_form_hand_computed():
    c = np.array([CX, CY])
    assert hesse_from_points([0.0, 0.0], [1280.0, 720.0], c)[0] == pytest.approx(0.0, abs=1e-9)  # through (cx, cy)
    rho, gamma = hesse_from_points([100.0, CY + 100.0], [900.0, CY + 100.0], c)    # horizontal, below the centre
    assert (rho, gamma) == pytest.approx((100.0, np.pi / 2))
    rho, gamma = hesse_from_points([CX - 50.0, 0.0], [CX - 50.0, 700.0], c)        # vertical, left of the centre
    assert (rho, gamma) == pytest.approx((50.0, np.pi))                              # gamma in (-pi, pi]
    rho, gamma = hesse_from_points([CX, CY - 30.0], [CX + 30.0, CY], c)             # 45 deg, up-right
    assert (rho, gamma) == pytest.approx((30.0 / np.sqrt(2.0), -np.pi / 4))
    # Direction does not matter; every (rho, gamma) satisfies the line equation at both points.
    rng = np.random.default_rng(1)
    for _ in range(200):
        p0, p1 = rng.uniform(0, 1280, 2), rng.uniform(0, 720, 2)
        r, g = hesse_from_points(p0, p1, c)
        assert (r, g) == pytest.approx(hesse_from_points(p1, p0, c), abs=1e-9)
        assert r >= 0.0 and -np.pi < g <= np.pi
        for p in (p0, p1):
            assert (p[0] - CX) * np.cos(g) + (p[1] - CY) * np.sin(g) == pytest.approx(r, abs=1e-6)
    assert normalize_hesse(-5.0, 0.25) == pytest.approx((5.0, 0.25 - np.pi))
    assert normalize_hesse(0.0, np.pi) == pytest.approx((0.0, 0.0))


def test_segment_clipping():
    lo, hi = [0.0, 0.0], [1279.0, 719.0]
    a, b = clip_segment_to_box([-100.0, 360.0], [700.0, 360.0], lo, hi)
    np.testing.assert_allclose([a, b], [[0.0, 360.0], [700.0, 360.0]])
    assert clip_segment_to_box([-100.0, -5.0], [-10.0, -50.0], lo, hi) is None
    cam = PinholeCamera(1280, 720, 1000.0, 1000.0, CX, CY)
    # From behind the camera to 10 m ahead on the road 1.4 m below: clipped at the minimum depth 1 m.
    seg = cam.image_segment(np.array([0.5, 1.4, -5.0]), np.array([0.5, 1.4, 10.0]), 1.0, 40.0)
    assert seg is not None
    np.testing.assert_allclose(seg[1], [CX + 50.0, CY + 140.0])
    assert seg[0][1] == pytest.approx(719.0)          # leaves the image at its bottom edge
    assert cam.image_segment(np.array([0.0, 1.0, -5.0]), np.array([0.0, 1.0, -1.0]), 1.0, 40.0) is None


def test_lane_marking_lines_match_the_projected_map_segment():
    marking = Polyline(11, "line_thin", "solid", [[0.0, -1.75, 0.0], [30.0, -1.75, 0.0], [60.0, -1.75, 0.0]])
    world = straight_world(polylines=[marking, Polyline(12, "curbstone", "high", [[0, 5, 0], [60, 5, 0]])])
    sensor = camera(world, lines={"sigma_rho_px": 0.0, "sigma_gamma_rad": 0.0, "sigma_endpoint_px": 0.0})
    state = world.trajectory.state(0.0)
    lines = sensor.measure(0.0, state).data["lines"]
    assert {ln["map_id"] for ln in lines} == {11}                      # curbstone is not a detected type
    pose = sensor.pose(state)
    for ln in lines:
        rho, gamma = ln["rho"], ln["gamma"]
        u0, v0, u1, v1 = ln["endpoints"]
        for u, v in ((u0, v0), (u1, v1)):
            assert (u - CX) * np.cos(gamma) + (v - CY) * np.sin(gamma) == pytest.approx(rho, abs=1e-6)
        # Map points of the marking inside the view project onto the same line.
        for x in (8.0, 20.0):
            p = pose.apply_inverse([x, -1.75, 0.0])
            u, v = sensor.camera.project(p)[0]
            if min(u0, u1) - 1e-6 <= u <= max(u0, u1) + 1e-6:
                assert (u - CX) * np.cos(gamma) + (v - CY) * np.sin(gamma) == pytest.approx(rho, abs=1e-6)
    # A marking to the right of the car is right of the image centre; the near segment (0-30 m) and the far one.
    assert all(ln["endpoints"][0] > CX and ln["endpoints"][2] > CX for ln in lines) and len(lines) == 2


def test_line_and_point_noise_statistics():
    marking = Polyline(5, "line_thin", "dashed", [[5.0, 1.75, 0.0], [25.0, 1.75, 0.0]])
    sign = Landmark(6, "traffic_sign", "de274", [30.0, -4.0, 2.3])
    world = straight_world([sign], [marking])
    state = world.trajectory.state(0.0)
    hesse = camera(world, lines={"sigma_rho_px": 5.0, "sigma_gamma_rad": 0.01}, points={"sigma_px": 3.0})
    rho, gamma, us = [], [], []
    for _ in range(3000):
        m = hesse.measure(0.0, state)
        ln = m.data["lines"][0]
        rho.append(ln["rho"] - ln["true_rho"])
        gamma.append(np.angle(np.exp(1j * (ln["gamma"] - ln["true_gamma"]))))
        us.append(m.data["points"][0]["uv"] - m.data["points"][0]["true_uv"])
    assert np.std(rho) == pytest.approx(5.0, rel=0.06) and abs(np.mean(rho)) < 0.4
    assert np.std(gamma) == pytest.approx(0.01, rel=0.06)
    assert np.std(us, axis=0) == pytest.approx([3.0, 3.0], rel=0.06)
    # Distance-dependent point noise: sigma_px at the reference distance, proportional beyond.
    dist = camera(world, points={"noise_model": "distance", "sigma_px": 10.0, "reference_distance_m": 20.0})
    p = dist.measure(0.0, state).data["points"][0]
    d = np.linalg.norm(dist.pose(state).apply_inverse(sign.position))
    assert np.sqrt(p["covariance"][0, 0]) == pytest.approx(10.0 * d / 20.0)
    # Endpoint noise model: the reported covariance matches the spread of (rho, gamma).
    ends = camera(world, lines={"noise_model": "endpoints", "sigma_endpoint_px": 2.0})
    samples, covs = [], []
    for _ in range(3000):
        ln = ends.measure(0.0, state).data["lines"][0]
        samples.append([ln["rho"] - ln["true_rho"], np.angle(np.exp(1j * (ln["gamma"] - ln["true_gamma"])))])
        covs.append(ln["covariance"])
    np.testing.assert_allclose(np.sqrt(np.diag(np.cov(np.array(samples).T))), np.sqrt(np.diag(np.mean(covs, axis=0))),
                               rtol=0.08)


def test_map_ids_withheld_and_endpoints_unknown():
    marking = Polyline(5, "line_thin", "dashed", [[5.0, 1.75, 0.0], [25.0, 1.75, 0.0]])
    world = straight_world([Landmark(6, "traffic_sign", "", [30.0, -4.0, 2.3])], [marking])
    sensor = camera(world, lines={"map_id_given": False, "endpoints_given": False}, points={"map_id_given": False})
    m = sensor.measure(0.0, world.trajectory.state(0.0))
    assert [ln["map_id"] for ln in m.data["lines"]] == [0]
    assert list(m.data["lines"][0]["endpoints"]) == [0.0] * 4
    assert [p["map_id"] for p in m.data["points"]] == [0]
