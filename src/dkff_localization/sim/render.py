"""Camera images of the map's lane markings, rendered with OpenCV (deterministic by seed).

Perspective projection of every painted piece (render_scene.marking_pieces: real width and dash pattern) onto
textured asphalt, with world-fixed soft shadows, occluding vehicles, a slowly varying exposure, blur, sensor
noise and, optionally, plumb_bob lens distortion (the raw image is sampled from a larger rectified canvas at
each raw pixel's undistorted position). The ground truth of each frame is the list of painted pieces in view
(rectified pixels) with the fraction of each that no vehicle hides.
"""
import cv2
import numpy as np

from .render_scene import TrafficModel, marking_pieces, shadow_factor

TEXTURE_PX, TEXTURE_M_PER_PX = 1024, 0.04      # asphalt tile: 41 m, 4 cm texels
ASPHALT_GREY, PAINT_GREY, SKY_GREY = 92.0, 215.0, 200.0
SHIFT = 4                                       # fillPoly sub-pixel bits


def asphalt_texture(seed):
    """Tileable grey asphalt: grain at three scales and a few darker tar patches."""
    rng = np.random.default_rng([seed, 17])
    tex = np.zeros((TEXTURE_PX, TEXTURE_PX), np.float32)
    for sigma, amp in ((0.7, 7.0), (3.0, 4.0), (25.0, 6.0)):
        n = rng.normal(0.0, 1.0, (TEXTURE_PX, TEXTURE_PX)).astype(np.float32)
        pad = int(4 * sigma) + 1   # periodic padding: the tile repeats without seams
        n = cv2.GaussianBlur(np.pad(n, pad, mode="wrap"), (0, 0), sigma)[pad:-pad, pad:-pad]
        tex += amp * n / max(float(n.std()), 1e-6)
    return ASPHALT_GREY + tex


def _clip_near(poly, near):
    """Sutherland-Hodgman: the part of a 3D polygon (camera frame) with z >= near."""
    out = []
    for i in range(len(poly)):
        p, q = poly[i], poly[(i + 1) % len(poly)]
        pin, qin = p[2] >= near, q[2] >= near
        if pin:
            out.append(p)
        if pin != qin:
            t = (near - p[2]) / (q[2] - p[2])
            out.append(p + t * (q - p))
    return np.array(out)


class CameraRenderer:
    """Renders mono8 images of one camera. `K` (3x3) of the output; `D` plumb_bob coefficients or None."""

    def __init__(self, hd_map, width, height, K, D=None, seed=1, near_m=0.8, max_range_m=90.0,
                 noise_grey=3.0, blur_px=(0.6, 1.3), exposure=(0.65, 1.35), shadows=True, vehicles=True):
        self.width, self.height = int(width), int(height)
        self.K = np.asarray(K, dtype=float)
        self.D = None if D is None or not np.any(D) else np.asarray(D, dtype=float).ravel()
        self.seed, self.near, self.max_range = int(seed), float(near_m), float(max_range_m)
        self.noise, self.blur, self.exposure = float(noise_grey), blur_px, exposure
        self.shadows, self.traffic = shadows, TrafficModel(seed) if vehicles else None
        self.ids, self.a, self.b, self.w = marking_pieces(hd_map)
        self.texture = asphalt_texture(seed)
        if self.D is None:
            self.canvas_K, self.canvas_size, self.maps = self.K, (self.width, self.height), None
        else:
            self._distortion_maps()
        # Ground coordinates and shadows vary smoothly: computed on a grid of every 4th pixel and interpolated.
        cw, ch = self.canvas_size
        self.grid_size = ((cw + 3) // 4 + 1, (ch + 3) // 4 + 1)
        u, v = np.meshgrid(np.arange(self.grid_size[0]) * 4.0, np.arange(self.grid_size[1]) * 4.0)
        Ki = np.linalg.inv(self.canvas_K)
        self.rays = np.stack([Ki[0, 0] * u + Ki[0, 2], Ki[1, 1] * v + Ki[1, 2], np.ones_like(u)], axis=-1)

    def _distortion_maps(self):
        """The rectified canvas that covers every raw pixel, and raw <- canvas sampling maps."""
        grid = np.stack(np.meshgrid(np.arange(self.width, dtype=np.float64),
                                    np.arange(self.height, dtype=np.float64)), axis=-1).reshape(-1, 1, 2)
        und = cv2.undistortPoints(grid, self.K, self.D, P=self.K).reshape(self.height, self.width, 2)
        lo = np.floor(und.reshape(-1, 2).min(axis=0)) - 2
        hi = np.ceil(und.reshape(-1, 2).max(axis=0)) + 2
        self.canvas_K = self.K.copy()
        self.canvas_K[0, 2] -= lo[0]
        self.canvas_K[1, 2] -= lo[1]
        self.canvas_size = (int(hi[0] - lo[0]) + 1, int(hi[1] - lo[1]) + 1)
        self.offset = lo
        self.maps = ((und[..., 0] - lo[0]).astype(np.float32), (und[..., 1] - lo[1]).astype(np.float32))

    def render(self, cam_pose, base_pose, t_s, frame_index):
        """(mono8 image, truth) for the camera at `cam_pose` (map <- camera_optical, sim.frames.Transform) with
        the vehicle at `base_pose` (map <- base_link: the ground plane and the vehicles)."""
        rng = np.random.default_rng([self.seed, 99, int(frame_index)])
        cw, ch = self.canvas_size
        R, c = cam_pose.R, cam_pose.t
        # Ground plane through base_link: intersection of the viewing rays (on the coarse grid).
        n, p0 = base_pose.R[:, 2], base_pose.t
        d = self.rays @ (R.T @ n)                       # n . (R ray)
        hit = d < -1e-6
        s = np.where(hit, (n @ (p0 - c)) / np.where(hit, d, -1.0), 1e4)
        s = np.minimum(s, 1e4)
        world = c + (self.rays @ R.T) * s[..., None]
        shade = shadow_factor(world[..., 0], world[..., 1], self.seed) if self.shadows else np.ones_like(s)
        def up(a):
            return cv2.resize(a.astype(np.float32), (self.grid_size[0] * 4 - 3, self.grid_size[1] * 4 - 3),
                              interpolation=cv2.INTER_LINEAR)[:ch, :cw]
        x, y, dist, shade, horizon = up(world[..., 0]), up(world[..., 1]), up(s), up(shade), up(d)
        ground = (horizon < -1e-6) & (dist < 400.0)
        mx = np.mod((x - x.flat[0]) / TEXTURE_M_PER_PX + x.flat[0] / TEXTURE_M_PER_PX % TEXTURE_PX, TEXTURE_PX)
        my = np.mod((y - y.flat[0]) / TEXTURE_M_PER_PX + y.flat[0] / TEXTURE_M_PER_PX % TEXTURE_PX, TEXTURE_PX)
        img = cv2.remap(self.texture, mx.astype(np.float32), my.astype(np.float32), cv2.INTER_LINEAR,
                        borderMode=cv2.BORDER_WRAP)
        # Far asphalt fades to its mean (texture below a pixel) and into the sky at the horizon.
        fade = np.clip((dist - 40.0) / 160.0, 0.0, 1.0)
        img = img * (1 - fade) + ASPHALT_GREY * fade
        img[~ground] = SKY_GREY
        truth = self._paint(img, cam_pose)
        img *= np.where(ground, shade, 1.0)
        occluder = np.zeros((ch, cw), np.uint8)
        if self.traffic is not None:
            self._vehicles(img, occluder, cam_pose, base_pose, t_s)
        self._visibility(truth, occluder)
        # Exposure drifts slowly (clouds, auto exposure) and flickers a little.
        lo, hi = self.exposure
        gain = 0.5 * (lo + hi) + 0.5 * (hi - lo) * np.sin(0.23 * t_s + self.seed) + rng.normal(0.0, 0.02)
        img *= float(gain)
        sigma = rng.uniform(*self.blur)
        img = cv2.GaussianBlur(img, (0, 0), sigma)
        if self.maps is not None:
            img = cv2.remap(img, self.maps[0], self.maps[1], cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
        noise = np.empty(img.shape, np.float32)
        cv2.setRNGSeed(int(rng.integers(1 << 31)))    # cv2.randn: the same noise, ten times faster than numpy
        cv2.randn(noise, 0.0, self.noise)
        img = img + noise
        return np.clip(img, 0, 255).astype(np.uint8), truth

    def _to_output(self, uv):
        """Canvas pixels -> rectified output pixels (they differ by the canvas offset when distorting)."""
        return uv if self.maps is None else uv + self.offset

    def _paint(self, img, cam_pose):
        """Fills the pieces in view; returns the truth: a list of dicts (id, p0, p1 in output pixels, depth)."""
        truth = []
        if not len(self.ids):
            return truth
        a, b = cam_pose.apply_inverse(self.a), cam_pose.apply_inverse(self.b)
        mid = 0.5 * (a + b)
        half = 0.5 * np.linalg.norm(b - a, axis=1)
        cand = np.flatnonzero((np.maximum(a[:, 2], b[:, 2]) > self.near) &
                              (np.linalg.norm(mid, axis=1) - half < self.max_range))
        Kc = self.canvas_K
        cw, ch = self.canvas_size
        for i in cand:
            seg = b[i] - a[i]
            # Lateral direction on the ground (camera frame): across the piece, perpendicular to the map's up.
            up = cam_pose.R.T @ np.array([0.0, 0.0, 1.0])
            lat = np.cross(seg, up)
            lat *= 0.5 * self.w[i] / max(np.linalg.norm(lat), 1e-9)
            quad = _clip_near(np.array([a[i] - lat, b[i] - lat, b[i] + lat, a[i] + lat]), self.near)
            if len(quad) < 3:
                continue
            uv = np.column_stack([Kc[0, 0] * quad[:, 0] / quad[:, 2] + Kc[0, 2],
                                  Kc[1, 1] * quad[:, 1] / quad[:, 2] + Kc[1, 2]])
            if uv[:, 0].max() < 0 or uv[:, 0].min() > cw or uv[:, 1].max() < 0 or uv[:, 1].min() > ch:
                continue
            if np.abs(uv).max() > 1e5:
                continue
            cv2.fillPoly(img, [np.round(uv * (1 << SHIFT)).astype(np.int32)], PAINT_GREY * (0.85 + 0.15 * ((i * 7919) % 97) / 97.0),
                         lineType=cv2.LINE_AA, shift=SHIFT)
            centre = _clip_near(np.array([a[i], b[i]]), self.near) if min(a[i][2], b[i][2]) < self.near else \
                np.array([a[i], b[i]])
            if len(centre) < 2:
                continue
            cuv = np.column_stack([Kc[0, 0] * centre[:, 0] / centre[:, 2] + Kc[0, 2],
                                   Kc[1, 1] * centre[:, 1] / centre[:, 2] + Kc[1, 2]])
            # Painted width in the image at both ends, across the image line (pixels a detector could resolve).
            edge = centre + lat
            euv = np.column_stack([Kc[0, 0] * edge[:, 0] / edge[:, 2] + Kc[0, 2],
                                   Kc[1, 1] * edge[:, 1] / edge[:, 2] + Kc[1, 2]])
            dirn = (cuv[1] - cuv[0]) / max(np.linalg.norm(cuv[1] - cuv[0]), 1e-9)
            across = np.abs((euv - cuv) @ np.array([-dirn[1], dirn[0]])) * 2.0
            truth.append({"id": int(self.ids[i]), "p0": self._to_output(cuv[0]), "p1": self._to_output(cuv[1]),
                          "depth0": float(centre[0][2]), "depth1": float(centre[1][2]), "width_m": float(self.w[i]),
                          "width_px": [float(across[0]), float(across[1])], "canvas": cuv})
        return truth

    def _vehicles(self, img, occluder, cam_pose, base_pose, t_s):
        """Dark boxes (and their contact shadows) of the traffic model; the occluder mask marks them."""
        to_cam = cam_pose.inverse() * base_pose
        Kc = self.canvas_K
        boxes = sorted(self.traffic.boxes(t_s), key=lambda bx: -bx[0])   # far first: near ones paint over
        for k, (bx, by, length, width, height) in enumerate(boxes):
            corners = np.array([[bx + sx * length / 2, by + sy * width / 2, z] for sx in (-1, 1) for sy in (-1, 1)
                                for z in (0.0, height)])
            pc = to_cam.apply(corners)
            if np.any(pc[:, 2] < self.near):
                continue
            uv = np.column_stack([Kc[0, 0] * pc[:, 0] / pc[:, 2] + Kc[0, 2], Kc[1, 1] * pc[:, 1] / pc[:, 2] + Kc[1, 2]])
            hull = cv2.convexHull(np.round(uv * (1 << SHIFT)).astype(np.int32))
            ground = np.array([[bx + sx * (length / 2 + 0.4), by + sy * (width / 2 + 0.3), 0.0]
                               for sx, sy in ((-1, -1), (1, -1), (1, 1), (-1, 1))])
            gc = to_cam.apply(ground)
            if np.all(gc[:, 2] > self.near):
                guv = np.column_stack([Kc[0, 0] * gc[:, 0] / gc[:, 2] + Kc[0, 2], Kc[1, 1] * gc[:, 1] / gc[:, 2] + Kc[1, 2]])
                cv2.fillConvexPoly(img, np.round(guv * (1 << SHIFT)).astype(np.int32), 35.0, cv2.LINE_AA, SHIFT)
            cv2.fillConvexPoly(img, hull, 45.0 + 50.0 * ((k + self.seed) % 3), cv2.LINE_AA, SHIFT)
            cv2.fillConvexPoly(occluder, hull, 255, cv2.LINE_8, SHIFT)

    @staticmethod
    def _visibility(truth, occluder):
        ch, cw = occluder.shape
        for t in truth:
            q = t.pop("canvas")
            pts = q[0] + np.linspace(0.0, 1.0, 24)[:, None] * (q[1] - q[0])
            inside = (pts[:, 0] >= 0) & (pts[:, 0] <= cw - 1) & (pts[:, 1] >= 0) & (pts[:, 1] <= ch - 1)
            ok = inside.copy()
            idx = np.flatnonzero(inside)
            ok[idx] = occluder[pts[idx, 1].astype(int), pts[idx, 0].astype(int)] == 0
            t["visible_fraction"] = float(np.mean(ok))
            t["visible"] = [bool(x) for x in ok]   # at 24 evenly spaced points from p0 to p1
