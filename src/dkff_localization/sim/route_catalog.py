"""A deterministic choice of test routes on a Lanelet2 map: open paths along the routing graph (no lane
changes) that contain tight turns, as the realistic evaluation drives them (docs/SIMULATOR.md).

Every start/goal pair of lanelets is a candidate path (lanelet2's shortest path, German vehicle rules). A
lanelet is a turn when the radius of its centreline, measured over a chord of turn_window_m, falls below
tight_radius_m somewhere. Candidates within [min_length_m, max_length_m] with at least one turn are ranked
by their number of turns, then by length, and picked greedily so that two chosen routes share at most
max_overlap of their lanelets (then by start id for ties): the same map gives the same list.
"""
from dataclasses import dataclass
from typing import List

import numpy as np

from .route import centreline, routing_graph


@dataclass
class CatalogRoute:
    start: int                 # lanelet ids, as route.start / route.goal with loop false
    goal: int
    lanelets: List[int]
    length_m: float
    turns: int                 # lanelets with a turn tighter than tight_radius_m
    min_radius_m: float        # tightest centreline radius along the route [m]

    def route_config(self):
        return {"start": int(self.start), "goal": int(self.goal), "loop": False}


def min_radius_m(points, window_m=3.0):
    """Smallest radius [m] of a polyline: heading change over arcs of window_m (inf for a straight)."""
    xy = np.asarray(points, dtype=float)[:, :2]
    seg = np.linalg.norm(np.diff(xy, axis=0), axis=1)
    keep = np.concatenate(([True], seg > 1e-6))
    xy = xy[keep]
    if len(xy) < 3:
        return np.inf
    seg = np.linalg.norm(np.diff(xy, axis=0), axis=1)
    s = np.concatenate(([0.0], np.cumsum(seg)))
    if s[-1] < window_m:
        window_m = s[-1]
    heading = np.unwrap(np.arctan2(np.diff(xy[:, 1]), np.diff(xy[:, 0])))
    s_mid = 0.5 * (s[1:] + s[:-1])
    grid = np.arange(0.0, s[-1] - window_m + 1e-9, 0.5)
    if len(grid) == 0 or len(s_mid) < 2:
        return np.inf
    h0, h1 = np.interp(grid, s_mid, heading), np.interp(grid + window_m, s_mid, heading)
    turn = np.max(np.abs(h1 - h0))
    return float(window_m / turn) if turn > 1e-9 else np.inf


def select_routes(lanelet_map, count=10, min_length_m=120.0, max_length_m=600.0, tight_radius_m=12.0,
                  max_overlap=0.5):
    """Up to `count` CatalogRoutes (fewer if the map has fewer distinct ones)."""
    graph = routing_graph(lanelet_map)
    lanelets = sorted(lanelet_map.laneletLayer, key=lambda ll: ll.id)
    length, radius = {}, {}
    for ll in lanelets:
        c = centreline(ll)
        length[ll.id] = float(np.sum(np.linalg.norm(np.diff(c[:, :2], axis=0), axis=1)))
        radius[ll.id] = min_radius_m(c)
    candidates = []
    for s in lanelets:
        for g in sorted(graph.reachableSet(s, 1e12, 0, False), key=lambda ll: ll.id):
            if g.id == s.id:
                continue
            p = graph.shortestPath(s, g, 0, False)
            if p is None:
                continue
            ids = [ll.id for ll in p]
            total = sum(length[i] for i in ids)
            turns = sum(1 for i in ids if radius[i] < tight_radius_m)
            if min_length_m <= total <= max_length_m and turns > 0:
                candidates.append(CatalogRoute(s.id, g.id, ids, total, turns, min(radius[i] for i in ids)))
    candidates.sort(key=lambda c: (-c.turns, -c.length_m, c.start, c.goal))
    chosen = []
    for c in candidates:
        mine = set(c.lanelets)
        if all(len(mine & set(o.lanelets)) <= max_overlap * min(len(mine), len(o.lanelets)) for o in chosen):
            chosen.append(c)
        if len(chosen) >= count:
            break
    return chosen
