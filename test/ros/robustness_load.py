#!/usr/bin/env python3
"""Load (issue 7, the bounded version of scripts/load_test): 1 kHz IMU plus 200 camera detections per frame at
30 Hz on wall time. The node must keep up: messages it never received (dropped by the bounded subscriber
queues) and measurements not fused are counted and stay below 1 %, and the fusion lag stays small."""
import time
import unittest

import rospy
import rostest
from dkff_localization.robustness import load

INPUTS = {"imu": "imu", "camera": "camera_landmarks", "gps": "gps", "odometry": "wheel_odometry"}


class Load(unittest.TestCase):
    def test_keeps_up_with_1khz_imu_and_200_detections_at_30hz(self):
        rospy.init_node("robustness_load")
        duration_s = rospy.get_param("~duration", 20.0)
        generator = load.LoadGenerator(duration_s=duration_s)
        recorder = None
        deadline = time.time() + 60.0
        while recorder is None and time.time() < deadline:
            try:
                recorder = load.LoadRecorder()
            except Exception:   # the node is not up yet
                time.sleep(0.5)
        self.assertIsNotNone(recorder, "no localizer node")
        _, _, cpu0 = recorder.sampler.sample()
        wall0 = time.monotonic()
        published = generator.run()
        wall = time.monotonic() - wall0
        _, rss, cpu1 = recorder.sampler.sample()
        time.sleep(3.0)   # the last /diagnostics (1 Hz) and ~local_filters
        lag_median, lag_max = recorder.lag_stats(skip=60)
        filters = recorder.filters()
        report = ["published over %.1f s: %s; CPU %.0f %% of a core, RSS %.0f MB, fusion lag median %.3f s max %.3f s"
                  % (wall, published, 100.0 * (cpu1 - cpu0) / wall, rss, lag_median, lag_max)]
        for key, name in INPUTS.items():
            received = recorder.received(name)
            f = filters[name]
            report.append("%s: published %d received %d (dropped %d) fused %d gated %d invalid %d late %d" % (
                name, published[key], received, published[key] - received, f.used, f.rejected_gate,
                f.rejected_invalid, f.dropped_late))
        rospy.loginfo("load: " + "; ".join(report))
        print("\n".join(report))
        self.assertEqual(generator.short_frames, 0, "frames with fewer than 200 detections in view")
        for key in ("imu", "camera"):
            name = INPUTS[key]
            dropped = published[key] - recorder.received(name)
            self.assertLessEqual(dropped, 0.01 * published[key], "%s: %d of %d messages dropped\n%s" % (
                name, dropped, published[key], "\n".join(report)))
        self.assertGreater(published["imu"], 0.9 * 1000.0 * wall, "the generator did not reach 1 kHz")
        # Before initialization (15 m of GPS track) detections wait; after it nearly all must be fused or gated.
        frames = recorder.frames_after_init(generator)
        self.assertGreater(frames, 0.7 * published["camera"], "initialized late\n%s" % "\n".join(report))
        f = filters["camera_landmarks"]
        self.assertGreater(f.used + f.rejected_gate, 0.97 * 200 * frames, "camera detections not fused (%d frames "
                           "after initialization)\n%s" % (frames, "\n".join(report)))
        self.assertLess(lag_median, 0.1, "\n".join(report))


if __name__ == "__main__":
    rostest.rosrun("dkff_localization", "robustness_load", Load)
