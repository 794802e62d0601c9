"""PCRLB (evaluation/pcrlb.py, pcrlb_models.py): on a linear Gaussian system the bound is the Kalman filter's
covariance; the numpy models' Jacobians agree with their own finite-difference-free structure."""
import numpy as np
import pytest

from dkff_localization.evaluation import pcrlb
from dkff_localization.evaluation import pcrlb_models as pm


def random_linear_system(rng, n=4, m=2):
    F = np.eye(n) + 0.1 * rng.standard_normal((n, n))
    A = rng.standard_normal((n, n))
    Q = 0.05 * (A @ A.T) + 0.01 * np.eye(n)
    H = rng.standard_normal((m, n))
    B = rng.standard_normal((m, m))
    R = 0.5 * (B @ B.T) + 0.1 * np.eye(m)
    return F, Q, H, R


def kalman_covariances(P0, F, Q, H, R, steps):
    P, out = P0.copy(), []
    for _ in range(steps):
        P = F @ P @ F.T + Q
        S = H @ P @ H.T + R
        K = P @ H.T @ np.linalg.inv(S)
        P = (np.eye(len(P)) - K @ H) @ P
        out.append(P)
    return out


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_tichavsky_equals_kalman_covariance_on_linear_gaussian_system(seed):
    rng = np.random.default_rng(seed)
    F, Q, H, R = random_linear_system(rng)
    P0 = np.diag(rng.uniform(0.5, 2.0, len(F)))
    info = H.T @ np.linalg.inv(R) @ H
    J = np.linalg.inv(P0)
    for P_kf in kalman_covariances(P0, F, Q, H, R, 30):
        J = pcrlb.tichavsky_step(J, F, Q, info)
        np.testing.assert_allclose(np.linalg.inv(J), P_kf, rtol=1e-9, atol=1e-12)


def test_covariance_form_equals_tichavsky_and_handles_singular_q():
    rng = np.random.default_rng(5)
    F, Q, H, R = random_linear_system(rng)
    info = H.T @ np.linalg.inv(R) @ H
    J = np.eye(len(F))
    np.testing.assert_allclose(pcrlb.covariance_form_step(J, F, Q, info), pcrlb.tichavsky_step(J, F, Q, info),
                               rtol=1e-9)
    # Q of rank 1 (noise on one state only): Tichavský's Q^-1 does not exist, the step still equals the KF.
    Q1 = np.zeros_like(Q)
    Q1[0, 0] = 0.3
    P_kf = kalman_covariances(np.eye(len(F)), F, Q1, H, R, 1)[0]
    J1 = pcrlb.pcrlb_step(J, F, Q1, info)
    np.testing.assert_allclose(np.linalg.inv(J1), P_kf, rtol=1e-9)


def test_recursion_equals_kalman_filter_for_a_linear_model_through_discretize():
    """A constant-velocity 1D model written as the vehicle model's translation (no turning) reproduces the
    KF of its own Van Loan discretization."""
    noise = pm.MotionNoise(car=False, accel_psd=0.5, side_slip_psd=0.0, yaw_accel_psd=0.0, steering_rate_psd=0.0,
                           pitch_accel_psd=0.0, c1_psd=0.0)
    x = np.zeros(pm.FULL_SIZE)
    x[pm.VX] = 5.0
    cols = np.array([pm.X, pm.VX])
    F, Q = pm.discretize(x, 0.1, noise, cols)
    np.testing.assert_allclose(F, [[1.0, 0.1], [0.0, 1.0]], atol=1e-9)
    # Continuous white acceleration q: Q = q [[dt^3/3, dt^2/2], [dt^2/2, dt]].
    np.testing.assert_allclose(Q, 0.5 * np.array([[1e-3 / 3, 5e-3], [5e-3, 0.1]]), rtol=1e-6)


def test_bound_decreases_with_more_information_and_is_finite():
    noise = pm.MotionNoise()
    x = np.zeros(pm.FULL_SIZE)
    x[pm.VX] = 10.0
    rec_a, rec_b = pcrlb.PcrlbRecursion("2d", noise), pcrlb.PcrlbRecursion("2d", noise)
    J0 = np.eye(7)
    rec_a.start(0.0, x, J0)
    rec_b.start(0.0, x, J0)
    X = np.array([[30.0, 5.0, 2.0], [40.0, -6.0, 3.0]])
    for k in range(1, 50):
        xk = x.copy()
        xk[pm.X] = 10.0 * 0.1 * k
        one = pm.information(lambda b: pm.h_point3d(b, X[:1], np.eye(3), np.zeros(3)), xk, rec_a.columns, np.eye(3))
        two = pm.information(lambda b: pm.h_point3d(b, X, np.eye(3), np.zeros(3)), xk, rec_a.columns, np.eye(6))
        rec_a.step(0.1 * k, xk, one)
        rec_b.step(0.1 * k, xk, two)
    _, lat_a, lon_a = rec_a.position_bounds()
    _, lat_b, lon_b = rec_b.position_bounds()
    assert np.all(np.isfinite(lat_a)) and np.all(lat_b[1:] <= lat_a[1:] + 1e-12)
    assert lon_b[-1] < lon_a[-1]


def test_camera_line_hesse_form_matches_projected_endpoints():
    """h_camera_lines gives the Hesse form (rho >= 0) of the line through the projected 3D points."""
    K = np.array([[1000.0, 0, 640.0], [0, 1000.0, 360.0], [0, 0, 1.0]])
    R_opt = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])   # base <- optical
    x = np.zeros(pm.FULL_SIZE)
    A, B = np.array([[10.0, 2.0, 0.0]]), np.array([[30.0, 2.5, 0.0]])
    rho, gamma = pm.h_camera_lines(x, A, B, R_opt, np.array([0.0, 0.0, 1.4]), K)[0]
    uv = pm.h_camera_points(x, np.vstack([A, B]), R_opt, np.array([0.0, 0.0, 1.4]), K)[0].reshape(2, 2)
    n = np.array([np.cos(gamma), np.sin(gamma)])
    assert rho >= 0.0
    np.testing.assert_allclose((uv - K[:2, 2]) @ n, [rho, rho], atol=1e-9)
