"""Landmark detections by a 3D sensor (lidar, radar, stereo) and the shared miss / false-detection model.

Every detector: each true detection is missed with probability miss_probability; the number of false
detections per message is Poisson(false_rate); map_id_given=false withholds the ids (0 = unknown, the
localizer associates); false detections carry id 0, or with false_detection_map_id "random" the id of a random
map element of the detected types (a wrong association for the localizer's gate to catch).
"""
import numpy as np

from .sensors import Measurement, Sensor, base_pose

DEFAULT_LANDMARK_TYPES = ["traffic_sign", "traffic_light", "pole"]


class DetectionModel:
    """miss_probability, false_rate [per message], map_id_given, false_detection_map_id (zero|random)."""

    def __init__(self, section, miss_probability=0.05, false_rate=0.1):
        self.miss_probability = section.probability("miss_probability", miss_probability)
        self.false_rate = section.number("false_rate", false_rate, minimum=0.0)
        self.map_id_given = section.boolean("map_id_given", True)
        self.false_map_id = section.text("false_detection_map_id", "zero", ("zero", "random"))

    def kept(self, rng, n):
        """Boolean mask of the n true detections that are not missed."""
        return rng.random(n) >= self.miss_probability

    def false_count(self, rng):
        return int(rng.poisson(self.false_rate)) if self.false_rate > 0.0 else 0

    def reported_id(self, true_id):
        return int(true_id) if self.map_id_given else 0

    def false_id(self, rng, candidate_ids):
        if self.false_map_id == "random" and self.map_id_given and len(candidate_ids):
            return int(candidate_ids[rng.integers(len(candidate_ids))])
        return 0


def landmarks_of_types(hd_map, types):
    """(ids (N,), positions (N, 3)) of the map landmarks whose type is listed."""
    chosen = [m for m in hd_map.landmarks if m.type in types]
    if not chosen:
        return np.zeros(0, dtype=np.uint64), np.zeros((0, 3))
    return np.array([m.id for m in chosen], dtype=np.uint64), np.array([m.position for m in chosen], dtype=float)


class LandmarkSensor3D(Sensor):
    """Map landmarks within [min_range_m, max_range_m] and the horizontal field of view, in the sensor frame.

    Noise: per-axis sigma_m [m] plus sigma_per_m [m per m of range] (isotropic growth); the message carries
    the 3x3 covariance it was drawn from.
    """
    default_rate_hz, default_frame = 10.0, "lidar"
    default_mount = {"xyz": [1.2, 0.0, 1.9], "rpy": [0.0, 0.0, 0.0]}

    def configure(self, s):
        self.types = s.strings("types", DEFAULT_LANDMARK_TYPES)
        self.min_range = s.number("min_range_m", 1.0, minimum=0.0)
        self.max_range = s.number("max_range_m", 50.0, positive=True)
        self.half_fov = 0.5 * np.radians(s.number("horizontal_fov_deg", 360.0, positive=True))
        self.sigma = s.vector("sigma_m", [0.1, 0.1, 0.1], 3)
        if np.any(self.sigma < 0):
            raise ValueError(f"{s.where}.sigma_m must be >= 0")
        self.sigma_per_m = s.number("sigma_per_m", 0.0, minimum=0.0)
        self.model = DetectionModel(s)
        self.ids, self.positions = landmarks_of_types(self.world.hd_map, self.types)

    def visible(self, state):
        """(ids, positions in the sensor frame) of the landmarks in range and field of view."""
        sensor = base_pose(state) * self.mount
        p = sensor.apply_inverse(self.positions) if len(self.positions) else np.zeros((0, 3))
        r = np.linalg.norm(p, axis=1)
        azimuth = np.arctan2(p[:, 1], p[:, 0])
        ok = (r >= self.min_range) & (r <= self.max_range) & (np.abs(azimuth) <= self.half_fov)
        return self.ids[ok], p[ok]

    def _sigma(self, range_m):
        return self.sigma + self.sigma_per_m * range_m

    def measure(self, t, state):
        ids, p = self.visible(state)
        keep = self.model.kept(self.rng, len(ids))
        detections = []
        for i, q in zip(ids[keep], p[keep]):
            sigma = self._sigma(np.linalg.norm(q))
            detections.append({"map_id": self.model.reported_id(i), "position": q + self._gauss(sigma),
                               "covariance": np.diag(sigma**2), "true_id": int(i)})
        for _ in range(self.model.false_count(self.rng)):
            r = self.rng.uniform(max(self.min_range, 1.0), self.max_range)
            az = self.rng.uniform(-self.half_fov, self.half_fov)
            q = np.array([r * np.cos(az), r * np.sin(az), self.rng.uniform(-1.5, 3.0)])
            detections.append({"map_id": self.model.false_id(self.rng, self.ids), "position": q,
                               "covariance": np.diag(self._sigma(r) ** 2), "true_id": 0})
        return Measurement(self.name, t, self.frame_id, {"detections": detections})
