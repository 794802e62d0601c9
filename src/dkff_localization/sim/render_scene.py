"""What the camera renderer draws, in world terms: painted marking pieces (real width and dash pattern), world-
fixed shadows, and vehicles near the ego vehicle. Deterministic functions of the seed and the time.

Paint: `line_thin` 0.12 m, `line_thick` 0.25 m, `stop_line` 0.30 m wide; subtype `dashed` is painted 3 m, gap
6 m along the polyline (German urban guide lines), everything else solid.
"""
import numpy as np

MARKING_WIDTH_M = {"line_thin": 0.12, "line_thick": 0.25, "stop_line": 0.30}
DASH_PAINT_M, DASH_GAP_M = 3.0, 6.0


def marking_pieces(hd_map, types=("line_thin", "line_thick", "stop_line")):
    """Painted straight pieces: (polyline ids (N,), a (N, 3), b (N, 3), widths (N,) [m]).

    A dash that spans a polyline vertex becomes two pieces, so every piece is straight in 3D.
    """
    ids, a_list, b_list, widths = [], [], [], []
    for pl in hd_map.polylines:
        if pl.type not in types:
            continue
        pts = np.asarray(pl.points, dtype=float)
        if len(pts) < 2:
            continue
        w = MARKING_WIDTH_M.get(pl.type, 0.12)
        seg_len = np.linalg.norm(np.diff(pts, axis=0), axis=1)
        s0 = np.concatenate([[0.0], np.cumsum(seg_len)])
        if pl.subtype == "dashed":
            period = DASH_PAINT_M + DASH_GAP_M
            starts = np.arange(0.0, s0[-1], period)
            intervals = [(s, min(s + DASH_PAINT_M, s0[-1])) for s in starts]
        else:
            intervals = [(0.0, s0[-1])]
        for lo, hi in intervals:
            for k in range(len(seg_len)):
                if seg_len[k] <= 1e-6 or s0[k + 1] <= lo or s0[k] >= hi:
                    continue
                t0 = (max(lo, s0[k]) - s0[k]) / seg_len[k]
                t1 = (min(hi, s0[k + 1]) - s0[k]) / seg_len[k]
                if (t1 - t0) * seg_len[k] < 0.05:
                    continue
                d = pts[k + 1] - pts[k]
                ids.append(pl.id)
                a_list.append(pts[k] + t0 * d)
                b_list.append(pts[k] + t1 * d)
                widths.append(w)
    return (np.array(ids, dtype=np.uint64), np.array(a_list).reshape(-1, 3), np.array(b_list).reshape(-1, 3),
            np.array(widths, dtype=float))


def _hash01(ix, iy, seed, k):
    """Uniform [0, 1) pseudo-random numbers of integer cells (vectorized, no state)."""
    h = (ix.astype(np.int64) * 73856093) ^ (iy.astype(np.int64) * 19349663) ^ (seed * 83492791 + k * 2654435761)
    h = (h ^ (h >> 13)) * 1274126177
    h = h ^ (h >> 16)
    return (h & 0xFFFFFF).astype(np.float64) / float(0x1000000)


def shadow_factor(x, y, seed, cell_m=18.0, probability=0.45, strength=0.55):
    """Brightness factor (1 = sunlit) of world-fixed soft shadows (trees, buildings) at ground points x, y."""
    ix, iy = np.floor(x / cell_m), np.floor(y / cell_m)
    shade = np.zeros_like(x)
    # The shadow of a cell may reach into its neighbours: look at the 3x3 cells around each point.
    for dx in (-1, 0, 1):
        for dy in (-1, 0, 1):
            cx, cy = ix + dx, iy + dy
            present = _hash01(cx, cy, seed, 1) < probability
            ox = (cx + _hash01(cx, cy, seed, 2)) * cell_m
            oy = (cy + _hash01(cx, cy, seed, 3)) * cell_m
            rx = 2.0 + 6.0 * _hash01(cx, cy, seed, 4)
            ry = 1.5 + 4.0 * _hash01(cx, cy, seed, 5)
            r = np.hypot((x - ox) / rx, (y - oy) / ry)
            soft = np.clip((1.15 - r) / 0.3, 0.0, 1.0)   # soft edge (penumbra) over ~30 % of the radius
            shade = np.maximum(shade, np.where(present, soft, 0.0))
    return 1.0 - strength * shade


class TrafficModel:
    """Vehicles around the ego vehicle, in its base_link frame: a leading car whose gap breathes, one in the
    next lane that comes and goes, and parked cars at the kerb. Boxes (centre x, y, length, width, height)."""

    def __init__(self, seed):
        rng = np.random.default_rng([seed, 4242])
        self.phase = rng.uniform(0.0, 2 * np.pi, 6)

    def boxes(self, t_s):
        p = self.phase
        out = []
        if np.sin(0.07 * t_s + p[0]) > -0.2:
            out.append((16.0 + 8.0 * np.sin(0.21 * t_s + p[1]), 0.15 * np.sin(0.13 * t_s + p[2]), 4.5, 1.8, 1.5))
        if np.sin(0.11 * t_s + p[3]) > 0.3:
            out.append((9.0 + 10.0 * np.sin(0.17 * t_s + p[4]), 3.4, 4.6, 1.85, 1.55))
        if np.sin(0.05 * t_s + p[5]) > 0.5:
            out.append((25.0 - (3.0 * t_s) % 40.0, -3.6, 4.3, 1.8, 1.45))
        return out
