"""Region-query benchmark on a synthetic grid city (scripts/benchmark_map_region is the command line)."""
import io
import time

import numpy as np

from .model import HdMapData, Landmark, Polyline
from .spatial_index import SpatialIndex

# Lateral offsets [m] of the lines of one street from its axis: two road borders, two lane markings.
_STREET_LINES = ((-4.5, "road_border", ""), (-1.6, "line_thin", "dashed"), (1.6, "line_thin", "dashed"),
                 (4.5, "road_border", ""))


def synthetic_grid_city(size_m=5000.0, block_m=100.0, spacing_m=2.0, seed=0):
    """A square city of streets every block_m in x and y; per street and block four polylines with points every
    spacing_m and a gentle height field; a traffic sign at every intersection corner. Defaults: about 1.04
    million polyline points in 20,400 polylines and 5,202 landmarks."""
    rng = np.random.default_rng(seed)
    n_streets = int(round(size_m / block_m)) + 1
    s = np.linspace(0.0, block_m, int(round(block_m / spacing_m)) + 1)
    height = lambda x, y: 5.0 * np.sin(x / 700.0) * np.cos(y / 900.0)  # noqa: E731  [m], hills of a few metres
    polylines, landmarks, next_id = [], [], 1
    for axis in (0, 1):  # streets along x, then along y
        for k in range(n_streets):
            for b in range(n_streets - 1):
                along = b * block_m + s
                for offset, kind, subtype in _STREET_LINES:
                    across = np.full_like(along, k * block_m + offset)
                    x, y = (along, across) if axis == 0 else (across, along)
                    polylines.append(Polyline(next_id, kind, subtype, np.column_stack((x, y, height(x, y)))))
                    next_id += 1
    for i in range(n_streets):
        for j in range(n_streets):
            for corner in ((6.0, 6.0), (-6.0, -6.0)):
                x, y = i * block_m + corner[0], j * block_m + corner[1]
                landmarks.append(Landmark(next_id, "traffic_sign", str(rng.choice(["de205", "de206", "de301"])),
                                          (x, y, height(x, y) + 2.0)))
                next_id += 1
    return HdMapData("utm", 49.0, 8.4, 0.0, polylines, landmarks)


def _percentiles_ms(samples_s):
    ms = 1000.0 * np.asarray(samples_s)
    return {"p50": float(np.percentile(ms, 50)), "p99": float(np.percentile(ms, 99)), "max": float(ms.max())}


def run(hd_map, radii_m=(100.0, 200.0), n_queries=500, cell_size_m=25.0, with_messages=True, seed=1):
    """Times the index build and, per radius, the index query (wall clock, and CPU time of this thread, which
    a busy machine does not inflate by preempting the process), the response message assembly (with element
    messages converted once, as the node does) and its serialization. Returns a dict of figures."""
    t0 = time.perf_counter()
    index = SpatialIndex(hd_map, cell_size_m)
    build_s = time.perf_counter() - t0
    result = {"points": hd_map.num_points, "polylines": len(hd_map.polylines), "landmarks": len(hd_map.landmarks),
              "segments": index.num_segments, "cell_size_m": cell_size_m, "build_s": build_s, "radii": {}}
    if with_messages:
        from . import conversion
        t0 = time.perf_counter()
        poly_msgs = [conversion.polyline_to_msg(p) for p in hd_map.polylines]
        lm_msgs = [conversion.landmark_to_msg(m) for m in hd_map.landmarks]
        result["element_messages_s"] = time.perf_counter() - t0
    all_xy = np.vstack([p.points[:, :2] for p in hd_map.polylines])
    lo, hi = all_xy.min(axis=0), all_xy.max(axis=0)
    rng = np.random.default_rng(seed)
    for radius in radii_m:
        query_s, query_cpu_s, message_s, serialize_s, n_elements, n_points = [], [], [], [], [], []
        for centre in rng.uniform(lo, hi, (n_queries, 2)):
            c0, t0 = time.thread_time(), time.perf_counter()
            poly_idx, lm_idx = index.query(centre, radius)
            query_s.append(time.perf_counter() - t0)
            query_cpu_s.append(time.thread_time() - c0)
            n_elements.append(len(poly_idx) + len(lm_idx))
            n_points.append(sum(len(hd_map.polylines[i].points) for i in poly_idx) + len(lm_idx))
            if with_messages:
                t0 = time.perf_counter()
                msg = conversion.to_msg(hd_map.subset(poly_idx, lm_idx), "map", None,
                                        [poly_msgs[i] for i in poly_idx], [lm_msgs[i] for i in lm_idx])
                message_s.append(time.perf_counter() - t0)
                t0 = time.perf_counter()
                msg.serialize(io.BytesIO())
                serialize_s.append(time.perf_counter() - t0)
        figures = {"query_ms": _percentiles_ms(query_s), "query_cpu_ms": _percentiles_ms(query_cpu_s),
                   "elements_mean": float(np.mean(n_elements)),
                   "points_mean": float(np.mean(n_points))}
        if with_messages:
            figures["message_ms"] = _percentiles_ms(message_s)
            figures["serialize_ms"] = _percentiles_ms(serialize_s)
            figures["total_ms"] = _percentiles_ms(np.add(np.add(query_s, message_s), serialize_s))
        result["radii"][radius] = figures
    return result
