"""Simulator stamp latency (issue 8): a stale measurement stamped at reception, unlike latency_s (a delivery
delay that keeps the true stamp)."""
import os

import numpy as np
import pytest

from dkff_localization.sim.params import ConfigError
from dkff_localization.sim.scenario import Scenario
from dkff_localization.sim.sensors import base_pose

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def scenario(sensors, duration=3.0, seed=3):
    return Scenario({"map": {"file": "maps/demo_town.osm", "base_elevation_file": "maps/demo_town_elevation.yaml"},
                     "duration": duration, "seed": seed, "sensors": sensors}, REPO)


def records(sc, sensor):
    return [(t, m) for t, m in sc.events() if m is not None and m.sensor == sensor]


def test_gps_stamped_late_describes_the_earlier_instant():
    sc = scenario({"gps": {"stamp_latency_s": 0.15, "latency_s": 0.02, "sigma_horizontal_m": 0.0,
                           "sigma_vertical_m": 0.0}})
    fixes = records(sc, "gps")
    assert len(fixes) >= 25
    gps = sc.sensor("gps")
    for t, m in fixes:
        assert m.true_stamp == pytest.approx(m.stamp - 0.15, abs=1e-12)
        assert t == pytest.approx(m.stamp + 0.02, abs=1e-12)      # delivered latency_s after the (late) stamp
        state = sc.trajectory.state(m.true_stamp)
        # The fix is the antenna at the described instant, not at the stamp: moving at ~10 m/s, those differ.
        at_true = np.asarray(m.data["true_position"])
        assert np.allclose(at_true, base_pose(state).apply(gps.mount.t), atol=1e-9)
        at_stamp = base_pose(sc.trajectory.state(m.stamp)).apply(gps.mount.t)
        if sc.trajectory.state(m.stamp).speed > 5.0:
            assert np.linalg.norm(at_stamp - at_true) > 0.7


def test_without_stamp_latency_the_stamp_is_the_instant_and_the_noise_is_unchanged():
    plain = records(scenario({"gps": {"latency_s": 0.1}}), "gps")
    late = records(scenario({"gps": {"stamp_latency_s": 0.1}}), "gps")
    for (t0, a), (t1, b) in zip(plain, late):
        assert a.true_stamp is None and a.describes_s == a.stamp
        assert t0 == pytest.approx(t1) and b.describes_s == pytest.approx(a.stamp)
        assert b.stamp == pytest.approx(a.stamp + 0.1)
        assert a.data["latitude"] == b.data["latitude"]          # same draw: only the stamp moved


def test_camera_frame_topics_share_the_late_stamp_other_sensors_keep_theirs():
    sc = scenario({"camera": {"stamp_latency_s": 0.05}})
    for t, m in sc.events():
        if m is None or m.sensor == "camera":
            continue
        assert m.true_stamp is None
    frames = records(scenario({"camera": {"stamp_latency_s": 0.05}}), "camera")
    assert frames and all(m.stamp == pytest.approx(m.true_stamp + 0.05) for _, m in frames)


def test_negative_stamp_latency_is_refused():
    with pytest.raises(ConfigError) as e:
        scenario({"gps": {"stamp_latency_s": -0.1}})
    assert "sensors.gps.stamp_latency_s" in str(e.value)
