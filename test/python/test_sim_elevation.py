"""Vertical clothoid height field (dkff_localization.sim.elevation) against closed forms."""
import numpy as np
import pytest

from dkff_localization.sim.elevation import (ClothoidPiece, ElevationError, ElevationProfile, VerticalAlignment,
                                             vertical_curve)
from dkff_localization.sim.town import town_elevation


def test_clothoid_curvature_is_linear_in_arc_length():
    a = VerticalAlignment(pieces=[ClothoidPiece(50.0, 0.001, 1e-4)])
    l_m = np.linspace(0.0, 50.0, 11)
    np.testing.assert_allclose(a.curvature_at_l(l_m), 0.001 + 1e-4 * l_m, atol=1e-15)
    np.testing.assert_allclose(a.theta_at_l(l_m), 0.001 * l_m + 0.5e-4 * l_m**2, atol=1e-15)


def test_circular_vertical_arc_matches_closed_form():
    # c constant: s = (sin th - sin th0) / c, z = (cos th0 - cos th) / c.
    c, th0 = 1.0 / 400.0, -0.05
    a = VerticalAlignment(theta0_rad=th0, pieces=[ClothoidPiece(40.0, c, 0.0)])
    th = th0 + c * np.linspace(0.0, 40.0, 9)
    s, z_closed = (np.sin(th) - np.sin(th0)) / c, (np.cos(th0) - np.cos(th)) / c
    z, theta, curv = a.evaluate(s)
    np.testing.assert_allclose(z, z_closed, atol=1e-9)
    np.testing.assert_allclose(theta, th, atol=1e-9)
    np.testing.assert_allclose(curv[:-1], c, atol=1e-12)   # the last sample is the end point itself


def test_clothoid_height_matches_fresnel_integrals():
    special = pytest.importorskip("scipy.special")
    c1 = 2e-4
    a = VerticalAlignment(pieces=[ClothoidPiece(60.0, 0.0, c1)])
    l_m = np.linspace(0.0, 60.0, 7)
    S, C = special.fresnel(l_m * np.sqrt(c1 / np.pi))
    scale = np.sqrt(np.pi / c1)
    z, _, _ = a.evaluate(scale * C)
    np.testing.assert_allclose(z, scale * S, atol=1e-9)


def test_crest_without_transitions_has_closed_form_height_and_length():
    # A circular crest from +5 % to -5 %: back at its start height, peak (1 - cos th0) R, length 2 R sin th0.
    radius = 400.0
    p = ElevationProfile.from_dict({"alignments": [{"grade0_pct": 5.0, "elements": [
        {"grade_pct": -5.0, "curvature": 1.0 / radius, "transition_m": 0.0}]}]})
    a = p.alignments[0]
    th0 = np.arctan(0.05)
    assert a.end_m == pytest.approx(2.0 * radius * np.sin(th0), abs=1e-9)
    assert a.z_knots[-1] == pytest.approx(0.0, abs=1e-9)
    peak_s = radius * np.sin(th0)
    assert p.height(peak_s, 0.0) == pytest.approx(radius * (1.0 - np.cos(th0)), abs=1e-9)


def test_vertical_curve_respects_curvature_limit_and_reaches_the_grade():
    pieces = vertical_curve(0.0, np.arctan(0.08), 1.0 / 400.0, 10.0)
    a = VerticalAlignment(pieces=pieces)
    l_m = np.linspace(0.0, a.length_m, 2001)
    assert np.max(np.abs(a.curvature_at_l(l_m))) <= 1.0 / 400.0 + 1e-12
    assert a.theta_end_rad == pytest.approx(np.arctan(0.08), abs=1e-12)
    # Entering clothoid: c ramps linearly from 0 to 1/400 over 10 m.
    np.testing.assert_allclose(a.curvature_at_l([0.0, 5.0, 10.0]), [0.0, 1.0 / 800.0, 1.0 / 400.0], atol=1e-12)
    # A small change cannot reach the full curvature: two clothoids with a lower peak.
    small = vertical_curve(0.0, 0.01, 1.0 / 400.0, 10.0)
    assert len(small) == 2 and sum(p.angle_change(p.length_m) for p in small) == pytest.approx(0.01, abs=1e-15)


def test_sag_goes_up_and_crest_goes_down():
    sag = vertical_curve(0.0, 0.05, 0.0025, 5.0)
    crest = vertical_curve(0.05, 0.0, 0.0025, 5.0)
    assert all(p.c0 >= 0 and p.c0 + p.c1 * p.length_m >= -1e-15 for p in sag)
    assert all(p.c0 <= 0 and p.c0 + p.c1 * p.length_m <= 1e-15 for p in crest)


def test_town_profile_keeps_grade_and_curvature_limits():
    p = ElevationProfile.from_dict(town_elevation())
    for a in p.alignments:
        s = np.linspace(a.s_knots[0] - 20.0, a.end_m + 20.0, 20001)
        _, theta, c = a.evaluate(s)
        assert np.max(np.abs(np.tan(theta))) <= 0.08 + 1e-9
        assert np.max(np.abs(c)) <= 1.0 / 400.0 + 1e-12
    grades = np.tan(p.alignments[0].evaluate(np.linspace(0, 300, 3001))[1])
    assert np.max(grades) == pytest.approx(0.08, abs=1e-6)   # the 8 % hill is really there


def test_height_field_derivatives_and_continuity():
    p = ElevationProfile.from_dict({"alignments": [
        {"direction_deg": 30.0, "start_m": 5.0, "z0_m": 1.0, "elements": [
            {"grade_pct": 6.0, "curvature": 0.004, "transition_m": 6.0}, {"length_m": 10.0},
            {"grade_pct": -3.0, "curvature": 0.004, "transition_m": 6.0}]},
        {"direction_deg": 120.0, "elements": [{"length_m": 30.0, "c0": 0.002, "c1": -1e-4}]}]})
    rng = np.random.default_rng(3)
    x, y = rng.uniform(-20, 120, 200), rng.uniform(-50, 80, 200)
    h = 1e-4
    fd = np.column_stack([(p.height(x + h, y) - p.height(x - h, y)) / (2 * h),
                          (p.height(x, y + h) - p.height(x, y - h)) / (2 * h)])
    np.testing.assert_allclose(p.gradient(x, y), fd, atol=1e-6)
    fdx = (p.gradient(x + h, y) - p.gradient(x - h, y)) / (2 * h)
    np.testing.assert_allclose(p.hessian(x, y)[:, :, 0], fdx, atol=1e-5)
    # Continuous everywhere, including piece boundaries and both ends.
    s = np.linspace(-10, 150, 160001)
    z = p.alignments[0].evaluate(s)[0]
    assert np.max(np.abs(np.diff(z))) < 0.1 * (s[1] - s[0]) + 1e-12
    # Flat profile and direction: a 90 deg alignment depends on y only.
    assert ElevationProfile.from_dict({}).height(3.0, 4.0) == 0.0
    q = ElevationProfile.from_dict({"alignments": [{"direction_deg": 90.0, "grade0_pct": 2.0}]})
    assert q.height(100.0, 10.0) == pytest.approx(0.2) and q.height(-5.0, 10.0) == pytest.approx(0.2)


@pytest.mark.parametrize("bad", [
    "hills", {"alignments": "x"}, {"alignments": [{"elements": [{"grade_pct": "steep", "curvature": 0.01}]}]},
    {"alignments": [{"elements": [{"grade_pct": 5.0, "curvature": 0.0}]}]},
    {"alignments": [{"elements": [{"length_m": -3.0}]}]},
    {"alignments": [{"elements": [{"radius": 3.0}]}]},
    {"alignments": [{"elements": [{"length_m": 100.0, "c0": 0.05}]}]},          # turns past 60 deg
    {"alignments": [{"direction_deg": float("nan")}]}])
def test_bad_profiles_raise_a_clear_error(bad):
    with pytest.raises(ElevationError):
        ElevationProfile.from_dict(bad)
