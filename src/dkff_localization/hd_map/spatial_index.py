"""A uniform-grid index over the segments of the map's polylines and its landmarks, for circle queries.

A region query returns the WHOLE elements (polylines are not clipped, ids and all points kept) that come within
`radius` of the centre, measured horizontally: the region is a vertical cylinder, the centre's z is ignored, so
a query around the vehicle finds the road on a hill as well as on the flat. Whole elements keep the map's ids
and topology intact for the localizer (it picks the segment it needs itself) at the cost of returning points
outside the circle.

The grid is stored sparsely: every segment is cut into pieces shorter than a cell, each piece is registered in
the (at most 2 x 2) cells its bounding box touches, and the (cell key, segment) pairs are sorted by key with
key = row * n_cols + col. The cells of one grid row inside the query's bounding box are then one contiguous
slice, found by binary search, so a query costs O(rows * log n + candidates) and memory does not grow with
empty space.
"""
import math

import numpy as np

# Pieces are at most this fraction of a cell long, so that a piece bounding box (padded by _PAD_M) stays
# narrower than a cell and touches at most two cells per axis.
_PIECE_FRACTION = 0.45
_PAD_M = 1e-6


def segment_distance_sq(a, b, c):
    """Squared horizontal distance [m^2] from point c (2,) to each segment a[i]-b[i] (arrays (S, 2))."""
    ab = b - a
    ac = c - a
    len_sq = np.einsum("ij,ij->i", ab, ab)
    t = np.divide(np.einsum("ij,ij->i", ac, ab), len_sq, out=np.zeros_like(len_sq), where=len_sq > 0.0)
    t = np.clip(t, 0.0, 1.0)
    d = ac - t[:, None] * ab
    return np.einsum("ij,ij->i", d, d)


class SpatialIndex:
    """Circle queries over an HdMapData's polylines and landmarks (indices into its lists)."""

    def __init__(self, hd_map, cell_size_m=25.0):
        if not (math.isfinite(cell_size_m) and cell_size_m > 0.0):
            raise ValueError(f"cell_size_m must be finite and > 0, got {cell_size_m}")
        self.cell_size_m = float(cell_size_m)
        self.num_polylines = len(hd_map.polylines)
        self.num_landmarks = len(hd_map.landmarks)
        a_parts, b_parts, owner_parts = [], [], []
        for i, p in enumerate(hd_map.polylines):
            xy = p.points[:, :2]
            if len(xy) == 0:
                continue
            if len(xy) == 1:  # a single-point polyline is a degenerate segment
                xy = np.vstack((xy, xy))
            a_parts.append(xy[:-1])
            b_parts.append(xy[1:])
            owner_parts.append(np.full(len(xy) - 1, i, dtype=np.int64))
        if hd_map.landmarks:
            lm = np.array([m.position[:2] for m in hd_map.landmarks], dtype=float)
            a_parts.append(lm)
            b_parts.append(lm)
            owner_parts.append(np.arange(self.num_landmarks, dtype=np.int64) + self.num_polylines)
        if a_parts:
            self._a = np.ascontiguousarray(np.vstack(a_parts))
            self._b = np.ascontiguousarray(np.vstack(b_parts))
            self._owner = np.concatenate(owner_parts)
        else:
            self._a = self._b = np.zeros((0, 2))
            self._owner = np.zeros(0, dtype=np.int64)
        self._build_grid()

    @property
    def num_segments(self):
        return len(self._owner)

    def _build_grid(self):
        cell = self.cell_size_m
        n = len(self._owner)
        if n == 0:
            self._origin = np.zeros(2)
            self._n_cols = self._n_rows = 0
            self._keys = np.zeros(0, dtype=np.int64)
            self._segments = np.zeros(0, dtype=np.int64)
            return
        self._origin = np.minimum(self._a.min(axis=0), self._b.min(axis=0)) - cell
        seg_len = np.linalg.norm(self._b - self._a, axis=1)
        n_pieces = np.maximum(1, np.ceil(seg_len / (_PIECE_FRACTION * cell))).astype(np.int64)
        seg_of_piece = np.repeat(np.arange(n, dtype=np.int64), n_pieces)
        first_piece = np.cumsum(n_pieces) - n_pieces
        k = np.arange(len(seg_of_piece), dtype=np.int64) - first_piece[seg_of_piece]
        t0 = (k / n_pieces[seg_of_piece])[:, None]
        t1 = ((k + 1) / n_pieces[seg_of_piece])[:, None]
        a, b = self._a[seg_of_piece], self._b[seg_of_piece]
        p0 = a + t0 * (b - a)
        p1 = a + t1 * (b - a)
        lo = np.floor((np.minimum(p0, p1) - _PAD_M - self._origin) / cell).astype(np.int64)
        hi = np.floor((np.maximum(p0, p1) + _PAD_M - self._origin) / cell).astype(np.int64)
        self._n_cols = int(max(hi[:, 0].max(), 0)) + 1
        self._n_rows = int(max(hi[:, 1].max(), 0)) + 1
        if self._n_cols * self._n_rows >= 2 ** 62:
            raise ValueError(f"map extent too large for a {cell} m grid")
        keys, segs = [], []
        for dx in (0, 1):
            for dy in (0, 1):
                use = (lo[:, 0] + dx <= hi[:, 0]) & (lo[:, 1] + dy <= hi[:, 1])
                keys.append((lo[use, 1] + dy) * self._n_cols + lo[use, 0] + dx)
                segs.append(seg_of_piece[use])
        keys = np.concatenate(keys)
        segs = np.concatenate(segs)
        # Sorted by cell, one entry per (cell, segment): the pieces of a long segment share cells.
        order = np.lexsort((segs, keys))
        keys, segs = keys[order], segs[order]
        keep = np.ones(len(keys), dtype=bool)
        keep[1:] = (keys[1:] != keys[:-1]) | (segs[1:] != segs[:-1])
        self._keys = keys[keep]
        self._segments = segs[keep]

    def query(self, center_xy, radius_m):
        """(polyline indices, landmark indices), ascending, of the elements within radius_m of center_xy."""
        cx, cy = float(center_xy[0]), float(center_xy[1])
        r = float(radius_m)
        if not (math.isfinite(cx) and math.isfinite(cy) and math.isfinite(r)) or r < 0.0:
            raise ValueError(f"region query needs a finite centre and a finite radius >= 0, got "
                             f"({cx}, {cy}), {r}")
        empty = np.zeros(0, dtype=np.int64)
        if len(self._keys) == 0:
            return empty, empty
        cell = self.cell_size_m
        # Clipped to the grid while still floats: a radius of 1e21 m or more would overflow the int64 cast
        # (to a negative cell index, i.e. an empty region).
        limit = np.array([self._n_cols, self._n_rows], dtype=float)
        lo = np.clip(np.floor((np.array([cx - r, cy - r]) - _PAD_M - self._origin) / cell), -1.0, limit)
        hi = np.clip(np.floor((np.array([cx + r, cy + r]) + _PAD_M - self._origin) / cell), -1.0, limit)
        c0, r0 = lo.astype(np.int64)
        c1, r1 = hi.astype(np.int64)
        c0, c1 = max(c0, 0), min(c1, self._n_cols - 1)
        r0, r1 = max(r0, 0), min(r1, self._n_rows - 1)
        if c0 > c1 or r0 > r1:
            return empty, empty
        rows = np.arange(r0, r1 + 1, dtype=np.int64) * self._n_cols
        starts = np.searchsorted(self._keys, rows + c0, side="left")
        stops = np.searchsorted(self._keys, rows + c1, side="right")
        slices = [self._segments[s:e] for s, e in zip(starts, stops) if e > s]
        if not slices:
            return empty, empty
        candidates = np.unique(np.concatenate(slices))
        d_sq = segment_distance_sq(self._a[candidates], self._b[candidates], np.array([cx, cy]))
        owners = np.unique(self._owner[candidates[d_sq <= r * r]])
        split = np.searchsorted(owners, self.num_polylines)
        return owners[:split], owners[split:] - self.num_polylines

    def region(self, hd_map, center_xy, radius_m):
        """The sub-map of `hd_map` (the map this index was built from) within radius_m of center_xy."""
        poly_idx, lm_idx = self.query(center_xy, radius_m)
        return hd_map.subset(poly_idx, lm_idx)
