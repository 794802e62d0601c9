"""A drivable route on a Lanelet2 map, planned with lanelet2's routing graph (German road rules, vehicle).

The route is a sequence of lanelets without lane changes (successive lanelets share their bound end points),
either the shortest path from a start to a goal lanelet or a loop start -> goal -> start. Its centreline is the
concatenation of the lanelets' centrelines (lanelet2 computes them from the left and right bounds).
"""
import os

import numpy as np


class RouteError(ValueError):
    """The map or the requested route cannot be driven."""


def load_lanelet_map(path, projection, origin):
    """(LaneletMap, z_offset) of an OSM file; z_offset makes z = altitude - origin altitude for utm."""
    import lanelet2.io
    import lanelet2.projection
    if not os.path.isfile(path):
        raise RouteError(f"{path}: no such map file")
    if not str(path).lower().endswith(".osm"):
        raise RouteError(f"{path}: routing needs a Lanelet2 .osm map")
    lat, lon, alt = (float(v) for v in origin)
    if projection == "utm":
        projector, z_offset = lanelet2.projection.UtmProjector(lanelet2.io.Origin(lat, lon)), -alt
    elif projection == "local_cartesian":
        projector, z_offset = lanelet2.projection.LocalCartesianProjector(lanelet2.io.Origin(lat, lon, alt)), 0.0
    else:
        raise RouteError(f"unknown projection '{projection}' (expected utm or local_cartesian)")
    try:
        return lanelet2.io.load(str(path), projector), z_offset
    except Exception as e:  # lanelet2 raises RuntimeError with the parser's message
        raise RouteError(f"{path}: not a valid Lanelet2 map ({str(e).strip().splitlines()[0] if str(e) else e})") \
            from None


def routing_graph(lanelet_map):
    import lanelet2.routing
    import lanelet2.traffic_rules
    rules = lanelet2.traffic_rules.create(lanelet2.traffic_rules.Locations.Germany,
                                          lanelet2.traffic_rules.Participants.Vehicle)
    return lanelet2.routing.RoutingGraph(lanelet_map, rules)


def _path(graph, start, goal):
    if start.id == goal.id:
        return [start]
    p = graph.shortestPath(start, goal, 0, False)
    return list(p) if p is not None else None


def _centreline_length_m(lanelet):
    return float(np.sum(np.linalg.norm(np.diff(centreline(lanelet)[:, :2], axis=0), axis=1)))


def _loop(graph, start, goal):
    """start -> goal -> back to start (ends where start begins), or None."""
    there, back = _path(graph, start, goal), _path(graph, goal, start)
    if there is None or back is None or start.id == goal.id:
        return None
    return there + back[1:-1]


def plan_route(lanelet_map, start="auto", goal="auto", loop=True, min_loop_m=300.0):
    """(lanelets, closed) for the requested route; "auto" searches every start and/or goal lanelet.

    With start and goal given, loop=True drives start -> goal -> start. With "auto" (and loop=True) the
    longest loop of at least min_loop_m [m] wins, since a loop can be driven for any duration; without one,
    the longest open path (the vehicle stops at its end).
    """
    graph = routing_graph(lanelet_map)
    lanelets = {ll.id: ll for ll in lanelet_map.laneletLayer}
    if not lanelets:
        raise RouteError("the map has no lanelets to drive")

    def lookup(i, what):
        try:
            return lanelets[int(i)]
        except (KeyError, TypeError, ValueError):
            raise RouteError(f"{what} lanelet {i!r} is not in the map") from None

    if start != "auto" and goal != "auto":
        s, g = lookup(start, "start"), lookup(goal, "goal")
        route = _loop(graph, s, g) if loop else _path(graph, s, g)
        if route is None:
            raise RouteError(f"no route from lanelet {s.id} to {g.id}" + (" and back" if loop else ""))
        return route, bool(loop)
    lengths = {}

    def route_length(route):
        for ll in route:
            if ll.id not in lengths:
                lengths[ll.id] = _centreline_length_m(ll)
        return sum(lengths[ll.id] for ll in route)

    starts = [lookup(start, "start")] if start != "auto" else [ll for _, ll in sorted(lanelets.items())]
    best = {True: (None, -1.0), False: (None, -1.0)}   # closed -> (route, length)
    for s in starts:
        goals = [lookup(goal, "goal")] if goal != "auto" else \
            sorted(graph.reachableSet(s, 1e12, 0, False), key=lambda ll: ll.id)
        for g in goals:
            for closed, route in ((True, _loop(graph, s, g) if loop else None), (False, _path(graph, s, g))):
                if route is not None and route_length(route) > best[closed][1]:
                    best[closed] = (route, route_length(route))
    if best[True][0] is not None and best[True][1] >= min_loop_m:
        return best[True][0], True
    if best[False][0] is None or best[False][1] <= 0.0:
        raise RouteError("no drivable route found in the map")
    return best[False][0], False


def centreline(lanelet, z_offset=0.0):
    return np.array([(p.x, p.y, p.z + z_offset) for p in lanelet.centerline], dtype=float)


def route_polyline(lanelets, z_offset=0.0):
    """The concatenated centreline (N, 3) of a lanelet sequence, shared end points kept once."""
    parts = []
    for ll in lanelets:
        c = centreline(ll, z_offset)
        if parts and np.linalg.norm(parts[-1][-1, :2] - c[0, :2]) < 1e-6:
            c = c[1:]
        parts.append(c)
    return np.vstack(parts)
