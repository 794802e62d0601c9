"""Evaluation metrics on hand-computed cases: frame rotation, interpolation, angle wrap, NEES bands."""
import numpy as np
import pytest

from dkff_localization.evaluation.metrics import error_stats, evaluate_trajectories, nees, nees_stats, summarize
from dkff_localization.evaluation.trajectory import EvaluationError, Trajectory, align, wrap_angle


def diagonal_truth(duration_s=20.0, rate_hz=10.0, speed=5.0, heading=np.pi / 4):
    t = np.arange(0.0, duration_s + 1e-9, 1.0 / rate_hz)
    p = np.column_stack([speed * t * np.cos(heading), speed * t * np.sin(heading), 0.1 * t])
    return Trajectory.from_arrays(t, p, np.full(len(t), heading))


def offset_estimate(truth_heading, lateral, longitudinal, stamps, speed=5.0, cov=None):
    """Positions that truth would have at the stamps, moved by a fixed offset in the truth heading frame."""
    c, s = np.cos(truth_heading), np.sin(truth_heading)
    p = np.column_stack([speed * stamps * c, speed * stamps * s, 0.1 * stamps])
    p[:, 0] += c * longitudinal - s * lateral
    p[:, 1] += s * longitudinal + c * lateral
    return Trajectory.from_arrays(stamps, p, np.full(len(stamps), truth_heading), cov)


def test_pure_lateral_offset_on_a_diagonal_path():
    truth = diagonal_truth()
    stamps = np.arange(0.05, 19.9, 1.0 / 7.0)   # between truth samples: exercises the interpolation
    e = evaluate_trajectories(offset_estimate(np.pi / 4, 0.3, 0.0, stamps), truth)
    s = summarize(e)
    assert s.errors["lateral"].rmse == pytest.approx(0.3, abs=1e-9)
    assert s.errors["lateral"].mean == pytest.approx(0.3, abs=1e-9)
    assert s.errors["longitudinal"].rmse == pytest.approx(0.0, abs=1e-9)
    assert s.errors["vertical"].rmse == pytest.approx(0.0, abs=1e-9)
    assert s.errors["lateral"].fraction_within == {0.1: 0.0, 0.2: 0.0, 0.5: 1.0}
    assert s.samples == len(stamps)


def test_offset_to_the_right_and_behind_has_negative_signs():
    heading = np.radians(-120.0)
    truth = diagonal_truth(heading=heading)
    e = evaluate_trajectories(offset_estimate(heading, -0.2, -0.7, np.arange(1.0, 10.0, 0.5)), truth)
    np.testing.assert_allclose(e.lateral_m, -0.2, atol=1e-9)
    np.testing.assert_allclose(e.longitudinal_m, -0.7, atol=1e-9)
    np.testing.assert_allclose(e.horizontal_m, np.hypot(0.2, 0.7), atol=1e-9)


def test_stats_of_a_known_sample():
    s = error_stats([0.05, -0.15, 0.3, -0.4, 1.0])
    assert s.rmse == pytest.approx(np.sqrt((0.05**2 + 0.15**2 + 0.3**2 + 0.4**2 + 1.0) / 5))
    assert s.mean == pytest.approx(0.16)
    assert s.max_abs == pytest.approx(1.0)
    assert s.fraction_within == {0.1: 0.2, 0.2: 0.4, 0.5: 0.8}
    assert s.p95_abs == pytest.approx(0.4 + 0.8 * 0.6)   # numpy's linear percentile between 0.4 and 1.0


def test_heading_error_wraps_around_pi():
    assert wrap_angle(np.radians(358.0)) == pytest.approx(np.radians(-2.0))
    assert wrap_angle(-np.pi) == pytest.approx(np.pi)
    t = np.array([0.0, 1.0, 2.0])
    p = np.zeros((3, 3))
    truth = Trajectory.from_arrays(t, p, np.radians([179.0, -179.0, -177.0]))
    # Halfway between 179 and -179 deg the truth heads at 180 deg, not 0 deg.
    est = Trajectory.from_arrays([0.0, 0.5, 1.5], np.zeros((3, 3)), np.radians([-179.0, 179.0, -179.0]))
    e = evaluate_trajectories(est, truth, max_gap_s=1.0)
    np.testing.assert_allclose(np.degrees(e.heading_rad), [2.0, -1.0, -1.0], atol=1e-9)


def test_estimates_outside_the_truth_or_in_its_gaps_are_dropped():
    t = np.concatenate([np.arange(0.0, 5.0, 0.1), np.arange(8.0, 10.0, 0.1)])   # 3 s gap of truth
    truth = Trajectory.from_arrays(t, np.zeros((len(t), 3)), np.zeros(len(t)))
    est = Trajectory.from_arrays([-1.0, 1.0, 6.0, 9.0, 11.0], np.zeros((5, 3)), np.zeros(5))
    np.testing.assert_allclose(align(est, truth, max_gap_s=0.5).stamps_s, [1.0, 9.0])
    with pytest.raises(EvaluationError, match="do not overlap"):
        align(Trajectory.from_arrays([20.0], np.zeros((1, 3)), [0.0]), truth)
    with pytest.raises(EvaluationError, match="gap longer than 0.5 s"):
        align(Trajectory.from_arrays([6.0], np.zeros((1, 3)), [0.0]), truth)


def test_bad_rows_are_dropped_and_unknown_covariance_gives_no_nees():
    cov = np.tile(np.eye(6), (4, 1, 1))
    cov[1, 0, 0] = -1.0          # ROS "unknown" covariance
    cov[2, 3, 3] = np.nan
    p = np.zeros((4, 3))
    p[3, 0] = np.inf
    traj = Trajectory.from_arrays([0.0, 1.0, 2.0, 3.0], p, np.zeros(4), cov)
    assert len(traj) == 3
    truth = Trajectory.from_arrays([0.0, 3.0], np.zeros((2, 3)), np.zeros(2))
    e = evaluate_trajectories(traj, truth, max_gap_s=3.0)
    assert np.isfinite(e.position_nees[0]) and np.isnan(e.position_nees[1:]).all()
    assert nees_stats(e.position_nees, e.position_nees_dof).count == 1


def test_sigmas_are_rotated_into_the_truth_heading_frame():
    cov = np.diag([4.0, 1.0, 0.25, 0.1, 0.1, 0.01])[None].repeat(2, axis=0)   # sigma x 2 m, y 1 m
    est = Trajectory.from_arrays([0.0, 1.0], np.zeros((2, 3)), np.full(2, np.pi / 2), cov)
    truth = Trajectory.from_arrays([0.0, 1.0], np.zeros((2, 3)), np.full(2, np.pi / 2))
    e = evaluate_trajectories(est, truth, max_gap_s=1.0)   # heading north: lateral is -x, longitudinal is +y
    np.testing.assert_allclose(e.sigma_lateral_m, 2.0)
    np.testing.assert_allclose(e.sigma_longitudinal_m, 1.0)
    np.testing.assert_allclose(e.sigma_vertical_m, 0.5)
    np.testing.assert_allclose(e.sigma_heading_rad, 0.1)


def test_chi_square_band_matches_closed_form():
    # For 2 degrees of freedom the chi-square quantile is -2 ln(1 - p).
    s = nees_stats(np.ones(10), dof=2, probability=0.95)
    assert s.sample_low == pytest.approx(-2.0 * np.log(1.0 - 0.025))
    assert s.sample_high == pytest.approx(-2.0 * np.log(1.0 - 0.975))
    assert nees([[3.0, 4.0]], [np.eye(2) * 25.0])[0] == pytest.approx(1.0)


def random_spd(rng, n):
    a = rng.normal(size=(n, n))
    return a @ a.T + n * np.eye(n)


def gaussian_run(rng, n, reported_scale, model_z=True):
    """Errors drawn from N(0, P_true); the estimate reports reported_scale * P_true."""
    p_true = random_spd(rng, 3) * 0.01
    truth_pos = np.cumsum(rng.normal(size=(n, 3)), axis=0)
    errors = rng.multivariate_normal(np.zeros(3), p_true, size=n)
    cov = np.zeros((n, 6, 6))
    cov[:, :3, :3] = reported_scale * p_true
    cov[:, 3, 3] = cov[:, 4, 4] = cov[:, 5, 5] = 1.0
    if not model_z:
        cov[:, 2, :] = cov[:, :, 2] = 0.0
        cov[:, 2, 2] = 1e6      # a 2D filter: z not estimated
    yaw = rng.uniform(-np.pi, np.pi, n)
    heading_err = rng.normal(scale=1.0, size=n)
    t = np.arange(n) * 0.1
    truth = Trajectory.from_arrays(t, truth_pos, yaw)
    est = Trajectory.from_arrays(t, truth_pos + errors, wrap_angle(yaw + heading_err), cov)
    return evaluate_trajectories(est, truth)


def test_nees_of_a_consistent_gaussian_sample_is_in_its_band():
    e = gaussian_run(np.random.default_rng(7), 2000, reported_scale=1.0)
    assert e.position_nees_dof == 3 and e.pose_nees_dof == 4
    for values, dof in ((e.position_nees, 3), (e.pose_nees, 4)):
        assert nees_stats(values, dof, probability=0.999).consistent
        s = nees_stats(values, dof)
        assert s.fraction_in_sample_interval == pytest.approx(0.95, abs=0.02)


def test_nees_of_an_overconfident_estimate_is_above_its_band():
    e = gaussian_run(np.random.default_rng(8), 2000, reported_scale=0.5)   # covariance half the truth
    s = nees_stats(e.position_nees, e.position_nees_dof, probability=0.999)
    assert not s.consistent and s.mean > s.band_high
    assert s.mean == pytest.approx(6.0, rel=0.1)   # E[NEES] = dof / scale


def test_nees_of_a_2d_filter_uses_the_horizontal_position_only():
    e = gaussian_run(np.random.default_rng(9), 1000, reported_scale=1.0, model_z=False)
    assert e.position_nees_dof == 2
    assert nees_stats(e.position_nees, 2, probability=0.999).consistent


def test_skipping_the_initial_convergence_leaves_those_samples_out():
    truth = diagonal_truth()
    stamps = np.arange(0.0, 10.0, 0.5)
    est = offset_estimate(np.pi / 4, 0.0, 0.0, stamps)
    est.position_m[stamps < 2.0, 0] += 3.0      # a converging start
    e = evaluate_trajectories(est, truth)
    assert summarize(e).errors["horizontal"].max_abs == pytest.approx(3.0)
    late = e.since(2.0)
    assert late.stamps_s[0] == pytest.approx(2.0) and len(late.pose_nees) == len(late.stamps_s)
    assert summarize(late).errors["horizontal"].max_abs == pytest.approx(0.0, abs=1e-9)
