"""Mono camera: rectified pinhole projection, image points of landmarks and Hesse lines of lane markings.

Pixels: u = cx + fx X/Z, v = cy + fy Y/Z with (X, Y, Z) in camera_optical (z forward, x right, y down).
A map polyline is a chain of straight 3D segments; each segment in view (clipped to depth [min_depth_m,
max_range_m] and to the image) is one detected line in Hesse normal form about the principal point,
(u - cx) cos(gamma) + (v - cy) sin(gamma) = rho with rho >= 0, gamma in (-pi, pi]; for rho = 0 the sign is
fixed by gamma in (-pi/2, pi/2]. Occlusion (e.g. behind a crest) is not modelled.
"""
import numpy as np

from .detections import DetectionModel, landmarks_of_types
from .frames import R_CAMERA_OPTICAL, Transform
from .sensors import Measurement, Sensor, base_pose

DEFAULT_LINE_TYPES = ["line_thin", "line_thick", "stop_line"]


def wrap_angle(a):
    """To (-pi, pi]."""
    return np.pi - np.mod(np.pi - a, 2.0 * np.pi)


def normalize_hesse(rho, gamma):
    """The (rho >= 0, gamma in (-pi, pi]) representative of the line (rho, gamma) == (-rho, gamma + pi)."""
    if rho < 0.0:
        rho, gamma = -rho, gamma + np.pi
    gamma = wrap_angle(gamma)
    if rho == 0.0 and not (-0.5 * np.pi < gamma <= 0.5 * np.pi):
        gamma = wrap_angle(gamma + np.pi)
    return float(rho), float(gamma)


def hesse_from_points(p0, p1, principal_point):
    """(rho [px], gamma [rad]) of the image line through pixels p0 != p1."""
    d = np.asarray(p1, dtype=float) - np.asarray(p0, dtype=float)
    n = np.array([-d[1], d[0]]) / np.hypot(d[0], d[1])
    rho = float(n @ (np.asarray(p0, dtype=float) - principal_point))
    return normalize_hesse(rho, float(np.arctan2(n[1], n[0])))


def foot_on_line(q, rho, gamma, principal_point):
    """Orthogonal projection of pixel q onto the Hesse line."""
    n = np.array([np.cos(gamma), np.sin(gamma)])
    rel = np.asarray(q, dtype=float) - principal_point
    return q - (rel @ n - rho) * n


def clip_segment_to_box(p0, p1, lo, hi):
    """Liang-Barsky: the part of segment p0-p1 inside the axis-aligned box [lo, hi], or None."""
    p0, p1 = np.asarray(p0, dtype=float), np.asarray(p1, dtype=float)
    d = p1 - p0
    t0, t1 = 0.0, 1.0
    for k in range(len(p0)):
        for num, den in ((p0[k] - lo[k], -d[k]), (hi[k] - p0[k], d[k])):
            if den == 0.0:
                if num < 0.0:
                    return None
                continue
            t = num / den
            if den < 0.0:
                t0 = max(t0, t)
            else:
                t1 = min(t1, t)
    if t0 > t1:
        return None
    return p0 + t0 * d, p0 + t1 * d


class PinholeCamera:
    """Intrinsics (rectified, no distortion) and the projection; the image spans [0, w-1] x [0, h-1]."""

    def __init__(self, width=1280, height=720, fx=1000.0, fy=1000.0, cx=None, cy=None):
        self.width, self.height, self.fx, self.fy = int(width), int(height), float(fx), float(fy)
        self.cx = 0.5 * self.width if cx is None else float(cx)
        self.cy = 0.5 * self.height if cy is None else float(cy)
        if self.width < 2 or self.height < 2 or self.fx <= 0 or self.fy <= 0:
            raise ValueError("camera width/height must be >= 2 px and fx, fy > 0")
        self.principal_point = np.array([self.cx, self.cy])
        self.K = np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    def project(self, p_optical):
        """Pixels (N, 2) of points (N, 3) in camera_optical (Z must be > 0)."""
        p = np.atleast_2d(p_optical)
        return np.column_stack([self.cx + self.fx * p[:, 0] / p[:, 2], self.cy + self.fy * p[:, 1] / p[:, 2]])

    def in_image(self, uv):
        uv = np.atleast_2d(uv)
        return (uv[:, 0] >= 0) & (uv[:, 0] <= self.width - 1) & (uv[:, 1] >= 0) & (uv[:, 1] <= self.height - 1)

    def image_segment(self, a, b, min_depth, max_depth):
        """The image segment (2 pixels) of the 3D segment a-b (camera_optical) in view, or None."""
        clipped = clip_segment_to_box(np.array([a[2]]), np.array([b[2]]), [min_depth], [max_depth])
        if clipped is None:
            return None
        za, zb = a[2], b[2]
        if za == zb:
            ta, tb = 0.0, 1.0
        else:
            ta, tb = (clipped[0][0] - za) / (zb - za), (clipped[1][0] - za) / (zb - za)
        a3, b3 = a + ta * (b - a), a + tb * (b - a)
        uv = self.project(np.vstack([a3, b3]))
        return clip_segment_to_box(uv[0], uv[1], [0.0, 0.0], [self.width - 1.0, self.height - 1.0])


class CameraSensor(Sensor):
    """CameraInfo plus image points (landmarks) and image lines (lane markings) of one exposure."""
    default_rate_hz, default_frame = 10.0, "camera"
    default_mount = {"xyz": [1.5, 0.0, 1.4], "rpy": [0.0, 0.05, 0.0]}   # pitch > 0: tilted down

    def configure(self, s):
        self.optical_frame_id = s.text("optical_frame_id", "camera_optical")
        self.camera = PinholeCamera(s.number("width", 1280, positive=True), s.number("height", 720, positive=True),
                                    s.number("fx", 1000.0, positive=True), s.number("fy", 1000.0, positive=True),
                                    s.raw("cx", None), s.raw("cy", None))
        self.min_depth = s.number("min_depth_m", 1.0, positive=True)
        self.optical = self.mount * Transform(R_CAMERA_OPTICAL)
        hd_map = self.world.hd_map
        p = s.section("points")
        self.points_enabled = p.boolean("enabled", True)
        self.point_types = p.strings("types", ["traffic_sign", "traffic_light", "pole"])
        self.point_range = p.number("max_range_m", 80.0, positive=True)
        self.point_noise_model = p.text("noise_model", "constant", ("constant", "distance"))
        self.sigma_px = p.number("sigma_px", 2.0, minimum=0.0)
        self.reference_distance = p.number("reference_distance_m", 20.0, positive=True)
        self.point_model = DetectionModel(p)
        self.landmark_ids, self.landmark_positions = landmarks_of_types(hd_map, self.point_types)
        ln = s.section("lines")
        self.lines_enabled = ln.boolean("enabled", True)
        self.line_types = ln.strings("types", DEFAULT_LINE_TYPES)
        self.line_range = ln.number("max_range_m", 40.0, positive=True)
        self.min_length_px = ln.number("min_length_px", 10.0, minimum=0.0)
        self.line_noise_model = ln.text("noise_model", "hesse", ("hesse", "endpoints"))
        self.sigma_rho = ln.number("sigma_rho_px", 2.0, minimum=0.0)
        self.sigma_gamma = ln.number("sigma_gamma_rad", 0.005, minimum=0.0)
        self.sigma_endpoint = ln.number("sigma_endpoint_px", 2.0, minimum=0.0)
        self.endpoints_given = ln.boolean("endpoints_given", True)
        self.line_model = DetectionModel(ln)
        segs = [(pl.id, a, b) for pl in hd_map.polylines if pl.type in self.line_types
                for a, b in zip(pl.points[:-1], pl.points[1:]) if np.linalg.norm(b - a) > 1e-6]
        self.segment_ids = np.array([s_[0] for s_ in segs], dtype=np.uint64)
        self.segment_a = np.array([s_[1] for s_ in segs]).reshape(-1, 3)
        self.segment_b = np.array([s_[2] for s_ in segs]).reshape(-1, 3)
        self.polyline_ids = np.unique(self.segment_ids)

    def pose(self, state):
        """map <- camera_optical."""
        return base_pose(state) * self.optical

    def point_sigma_px(self, distance_m):
        if self.point_noise_model == "distance":
            return self.sigma_px * distance_m / self.reference_distance
        return self.sigma_px

    def visible_points(self, state):
        """(ids, pixels (N, 2), distances [m]) of landmarks in view."""
        if not len(self.landmark_ids):
            return self.landmark_ids, np.zeros((0, 2)), np.zeros(0)
        p = self.pose(state).apply_inverse(self.landmark_positions)
        dist = np.linalg.norm(p, axis=1)
        front = (p[:, 2] >= self.min_depth) & (dist <= self.point_range)
        uv = np.zeros((len(p), 2))
        uv[front] = self.camera.project(p[front])
        ok = front & self.camera.in_image(uv)
        return self.landmark_ids[ok], uv[ok], dist[ok]

    def visible_lines(self, state):
        """List of (polyline id, p0, p1) image segments of the map segments in view."""
        if not len(self.segment_ids):
            return []
        cam = self.pose(state)
        a, b = cam.apply_inverse(self.segment_a), cam.apply_inverse(self.segment_b)
        # Cheap cull: a segment wholly behind, or wholly beyond range, cannot be seen.
        half = 0.5 * np.linalg.norm(b - a, axis=1)
        near = ~((a[:, 2] < self.min_depth) & (b[:, 2] < self.min_depth)) & \
            (np.linalg.norm(0.5 * (a + b), axis=1) - half <= self.line_range)
        out = []
        for i in np.flatnonzero(near):
            seg = self.camera.image_segment(a[i], b[i], self.min_depth, self.line_range)
            if seg is not None and np.linalg.norm(seg[1] - seg[0]) >= max(self.min_length_px, 1e-6):
                out.append((int(self.segment_ids[i]), seg[0], seg[1]))
        return out

    def _points(self, state):
        ids, uv, dist = self.visible_points(state)
        keep = self.point_model.kept(self.rng, len(ids))
        out = []
        for i, q, d in zip(ids[keep], uv[keep], dist[keep]):
            sigma = self.point_sigma_px(d)
            out.append({"map_id": self.point_model.reported_id(i), "uv": q + self._gauss(np.full(2, sigma)),
                        "covariance": np.diag([sigma**2, sigma**2]), "true_id": int(i), "true_uv": q})
        cam = self.camera
        for _ in range(self.point_model.false_count(self.rng)):
            q = np.array([self.rng.uniform(0, cam.width - 1), self.rng.uniform(0, cam.height - 1)])
            sigma = self.point_sigma_px(self.reference_distance)
            out.append({"map_id": self.point_model.false_id(self.rng, self.landmark_ids), "uv": q,
                        "covariance": np.diag([sigma**2, sigma**2]), "true_id": 0, "true_uv": q})
        return out

    def _noisy_line(self, p0, p1):
        """(rho, gamma, covariance 2x2, endpoints (4,)) of a detection of the image segment p0-p1."""
        c = self.camera.principal_point
        if self.line_noise_model == "endpoints":
            q0, q1 = p0 + self._gauss(np.full(2, self.sigma_endpoint)), p1 + self._gauss(np.full(2, self.sigma_endpoint))
            rho, gamma = hesse_from_points(q0, q1, c)
            J = np.zeros((2, 4))
            h = 1e-4
            for k in range(4):
                e = np.zeros(4)
                e[k] = h
                r_p, g_p = hesse_from_points(q0 + e[:2], q1 + e[2:], c)
                r_m, g_m = hesse_from_points(q0 - e[:2], q1 - e[2:], c)
                J[:, k] = [(r_p - r_m) / (2 * h), wrap_angle(g_p - g_m) / (2 * h)]
            return rho, gamma, self.sigma_endpoint**2 * J @ J.T, np.concatenate([q0, q1])
        rho, gamma = hesse_from_points(p0, p1, c)
        rho, gamma = normalize_hesse(rho + self._gauss(self.sigma_rho), gamma + self._gauss(self.sigma_gamma))
        t = (p1 - p0) / np.linalg.norm(p1 - p0)
        ends = [foot_on_line(p + t * self._gauss(self.sigma_endpoint), rho, gamma, c) for p in (p0, p1)]
        return rho, gamma, np.diag([self.sigma_rho**2, self.sigma_gamma**2]), np.concatenate(ends)

    def _lines(self, state):
        visible = self.visible_lines(state)
        keep = self.line_model.kept(self.rng, len(visible))
        out = []
        cam = self.camera
        for (pid, p0, p1), k in zip(visible, keep):
            if not k:
                continue
            rho, gamma, cov, ends = self._noisy_line(p0, p1)
            true_rho, true_gamma = hesse_from_points(p0, p1, cam.principal_point)
            out.append({"map_id": self.line_model.reported_id(pid), "rho": rho, "gamma": gamma, "covariance": cov,
                        "endpoints": ends if self.endpoints_given else np.zeros(4), "true_id": pid,
                        "true_rho": true_rho, "true_gamma": true_gamma, "true_endpoints": np.concatenate([p0, p1])})
        for _ in range(self.line_model.false_count(self.rng)):
            p0, p1 = (np.array([self.rng.uniform(0, cam.width - 1), self.rng.uniform(0.5 * cam.height, cam.height - 1)])
                      for _ in range(2))
            if np.linalg.norm(p1 - p0) < 1.0:
                continue
            rho, gamma = hesse_from_points(p0, p1, cam.principal_point)
            out.append({"map_id": self.line_model.false_id(self.rng, self.polyline_ids), "rho": rho, "gamma": gamma,
                        "covariance": np.diag([self.sigma_rho**2, self.sigma_gamma**2]),
                        "endpoints": np.concatenate([p0, p1]) if self.endpoints_given else np.zeros(4),
                        "true_id": 0, "true_rho": rho, "true_gamma": gamma, "true_endpoints": np.concatenate([p0, p1])})
        return out

    def measure(self, t, state):
        return Measurement(self.name, t, self.optical_frame_id, {
            "camera": self.camera,
            "points": self._points(state) if self.points_enabled else None,
            "lines": self._lines(state) if self.lines_enabled else None})
