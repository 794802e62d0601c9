"""The package's synthetic demo town: a 3 x 3 street grid (4 blocks) with hills, as Lanelet2 OSM and YAML.

Streets have two lanes (right-hand traffic, LANE_WIDTH_M each): a dashed line_thin centre line, solid line_thin
edge lines, high curbstones CURB_OFFSET_M outside the edges. Junctions have curved connector lanelets
(concentric quarter arcs), stop lines at junctions with three or more arms, traffic lights at the four-way
junction, stop/priority signs at T junctions, curve signs before the corners; speed-limit signs after every
junction and street lamps (poles) along the streets. Heights come from town_elevation(): vertical clothoids
with grades up to 8 % and vertical curvature up to 1/400 1/m, flat at the junctions so roads have no cross
slope. Written through lanelet2.io.write with a UTM projector at ORIGIN; deterministic ids and order.
"""
import math

import numpy as np

from .elevation import ElevationProfile

ORIGIN = (49.02, 8.43, 0.0)            # latitude [deg], longitude [deg], altitude [m]; projection utm
STREETS_X_M = (0.0, 150.0, 300.0)      # north-south streets
STREETS_Y_M = (0.0, 120.0, 240.0)      # east-west streets
LANE_WIDTH_M = 3.5
JUNCTION_HALF_M = 12.0                 # lanes end this far from a junction centre; connectors cross it
CURB_OFFSET_M = 0.5
SIDEWALK_OFFSET_M = 1.5                # poles and signs stand this far outside the curb
STRAIGHT_STEP_M = 5.0
ARC_STEP_M = 2.0
POLE_SPACING_M = 30.0
ID_BASE = {"point": 100000, "line": 200000, "lanelet": 300000, "regulatory": 400000}


def town_elevation():
    """The hills as an ElevationProfile dict: one alignment along x, one along y, flat near every street."""
    c = 1.0 / 400.0
    return {"alignments": [
        {"direction_deg": 0.0, "start_m": 13.0, "z0_m": 0.0, "grade0_pct": 0.0, "elements": [
            {"grade_pct": 8.0, "curvature": c, "transition_m": 10.0}, {"length_m": 30.0},
            {"grade_pct": 0.0, "curvature": c, "transition_m": 10.0}, {"length_m": 36.0},
            {"grade_pct": 5.0, "curvature": c, "transition_m": 10.0},
            {"grade_pct": -5.0, "curvature": c, "transition_m": 10.0},
            {"grade_pct": 0.0, "curvature": c, "transition_m": 10.0}]},
        {"direction_deg": 90.0, "start_m": 13.0, "z0_m": 0.0, "grade0_pct": 0.0, "elements": [
            {"grade_pct": -4.0, "curvature": c, "transition_m": 8.0},
            {"grade_pct": 4.0, "curvature": c, "transition_m": 8.0},
            {"grade_pct": 0.0, "curvature": c, "transition_m": 8.0}, {"length_m": 32.0},
            {"grade_pct": -6.0, "curvature": c, "transition_m": 10.0}, {"length_m": 20.0},
            {"grade_pct": 0.0, "curvature": c, "transition_m": 10.0}]}]}


def _rot90(v):
    return np.array([-v[1], v[0]])


def _straight(p, q, step=STRAIGHT_STEP_M):
    n = max(1, int(math.ceil(np.linalg.norm(q - p) / step - 1e-9)))
    return [p + (q - p) * k / n for k in range(n + 1)]


def _arc(centre, start, end, left_turn, n):
    """n segments of the quarter arc about centre from start to end (counter-clockwise for a left turn)."""
    r = np.linalg.norm(start - centre)
    a0 = math.atan2(start[1] - centre[1], start[0] - centre[0])
    sweep = 0.5 * math.pi if left_turn else -0.5 * math.pi
    pts = [centre + r * np.array([math.cos(a0 + sweep * k / n), math.sin(a0 + sweep * k / n)]) for k in range(n + 1)]
    pts[-1] = end
    return pts


class _Builder:
    """Creates lanelet2 primitives with deterministic ids; ground points are shared by position."""

    def __init__(self):
        import lanelet2.core as ll
        self.ll = ll
        self.elevation = ElevationProfile.from_dict(town_elevation())
        self.map = ll.LaneletMap()
        self.ids = dict(ID_BASE)
        self.ground = {}
        self.shared_lines = {}
        self.raised = []            # (point, height above ground [m]); z is set in one vectorized pass

    def finish(self):
        """Gives every point its height: the road surface from the elevation profile plus its offset."""
        pts = [(p, 0.0) for p in self.ground.values()] + self.raised
        xs = np.array([p.x for p, _ in pts])
        zs = self.elevation.height(xs, np.array([p.y for p, _ in pts]))
        for (p, dz), z in zip(pts, zs):
            p.z = round(float(z) + dz, 6) + 0.0   # micrometres; no "-0" in the file
        return self.map

    def _id(self, kind):
        self.ids[kind] += 1
        return self.ids[kind]

    def point(self, xy, dz=0.0, attributes=None):
        if dz == 0.0 and attributes is None:
            key = (round(float(xy[0]), 6), round(float(xy[1]), 6))
            if key not in self.ground:
                self.ground[key] = self.ll.Point3d(self._id("point"), float(xy[0]), float(xy[1]), 0.0)
            return self.ground[key]
        p = self.ll.Point3d(self._id("point"), float(xy[0]), float(xy[1]), 0.0, self.ll.AttributeMap(attributes or {}))
        self.raised.append((p, dz))
        return p

    def line(self, xys, kind, subtype=None, dz=0.0, extra=None, add=True):
        attributes = {"type": kind}
        if subtype:
            attributes["subtype"] = subtype
        attributes.update(extra or {})
        ls = self.ll.LineString3d(self._id("line"), [self.point(p, dz) for p in xys], self.ll.AttributeMap(attributes))
        if add:
            self.map.add(ls)
        return ls

    def shared(self, key, make):
        """A line string used by two lanelets in opposite directions: created once, the second gets it inverted."""
        if key in self.shared_lines:
            return self.shared_lines[key].invert()
        self.shared_lines[key] = make()
        return self.shared_lines[key]

    def lanelet(self, left, right):
        lanelet = self.ll.Lanelet(self._id("lanelet"), left, right, self.ll.AttributeMap(
            {"type": "lanelet", "subtype": "road", "location": "urban", "one_way": "yes", "speed_limit": "50"}))
        self.map.add(lanelet)
        return lanelet

    def sign(self, foot_xy, across, subtype, dz=2.0, height=0.6, kind="traffic_sign", width=0.6):
        """A sign (or light) face as Lanelet2 draws it: its bottom edge, across the road, dz above ground."""
        half = 0.5 * width * across
        return self.line([foot_xy - half, foot_xy + half], kind, subtype, dz=dz, extra={"height": f"{height:.1f}"})


def _arms(x, y):
    """Unit vectors from junction (x, y) along its streets, in the order east, north, west, south."""
    arms = []
    for d, ok in (((1, 0), x < STREETS_X_M[-1]), ((0, 1), y < STREETS_Y_M[-1]), ((-1, 0), x > STREETS_X_M[0]),
                  ((0, -1), y > STREETS_Y_M[0])):
        if ok:
            arms.append(np.array(d, dtype=float))
    return arms


def _key(junction, arm):
    """Identifies the lane driving into a junction from the street along `arm`."""
    return tuple(np.round(np.concatenate([junction, arm]), 6))


def _street_segment(b, p, q, incoming):
    """Both lanes of the street axis p -> q; registers each lane under the junction it drives into."""
    w, d = LANE_WIDTH_M, (q - p) / np.linalg.norm(q - p)
    n = _rot90(d)
    centre = b.line(_straight(p, q), "line_thin", "dashed", add=False)
    right = b.line(_straight(p - w * n, q - w * n), "line_thin", "solid", add=False)
    left = b.line(_straight(q + w * n, p + w * n), "line_thin", "solid", add=False)
    incoming[_key(q + JUNCTION_HALF_M * d, -d)] = b.lanelet(centre, right)
    incoming[_key(p - JUNCTION_HALF_M * d, d)] = b.lanelet(centre.invert(), left)
    for side in (1.0, -1.0):
        off = side * (w + CURB_OFFSET_M) * n
        b.line(_straight(p + off, q + off), "curbstone", "high")
    length = np.linalg.norm(q - p)
    lamp = w + CURB_OFFSET_M + SIDEWALK_OFFSET_M
    for k, s in enumerate(np.arange(0.5 * POLE_SPACING_M, length, POLE_SPACING_M)):
        side = 1.0 if k % 2 == 0 else -1.0
        b.map.add(b.point(p + s * d + side * lamp * n, attributes={"type": "pole", "subtype": "street_lamp",
                                                                  "height": "6.0"}))
    for start, direction, right_normal in ((p, d, -n), (q, -d, n)):
        b.sign(start + 10.0 * direction + lamp * right_normal, right_normal, "de274")


def _junction(b, c, incoming):
    w, J = LANE_WIDTH_M, JUNCTION_HALF_M
    arms = _arms(*c)
    lamp = w + CURB_OFFSET_M + SIDEWALK_OFFSET_M
    for a in arms:
        n_in = _rot90(-a)                      # left normal of the lane driving into the junction along -a
        lane_in = incoming[_key(c, a)]
        for bb in arms:
            if np.allclose(a, bb):
                continue
            left_turn = float(np.cross(-a, bb)) > 0.0
            straight = np.allclose(bb, -a)
            l0, r0 = c + J * a, c + J * a - w * n_in
            l1, r1 = c + J * bb, c + J * bb - w * _rot90(bb)
            if straight:
                lp, rp = _straight(l0, l1), _straight(r0, r1)
            else:
                o = c + J * (a + bb)
                n = int(math.ceil((J + w) * 0.5 * math.pi / ARC_STEP_M))
                lp, rp = _arc(o, l0, l1, left_turn, n), _arc(o, r0, r1, left_turn, n)
            corner = len(arms) == 2
            right_open = not any(np.allclose(-n_in, x) for x in arms)   # no street on the right: a road edge
            right_kind = ("line_thin", "solid") if (not left_turn and not straight) or corner or \
                (straight and right_open) else ("virtual", None)
            if corner:
                key = tuple(sorted([tuple(np.round(l0, 6)), tuple(np.round(l1, 6))]))
                left = b.shared(key, lambda: b.line(lp, "line_thin", "dashed", add=False))
            else:
                left = b.line(lp, "virtual", add=False)
            b.lanelet(left, b.line(rp, *right_kind, add=False))
        stop_foot = c + J * a - lamp * n_in
        if len(arms) >= 3:
            stop = b.line([c + J * a, c + J * a - w * n_in], "stop_line")
            if len(arms) == 4:
                light = b.sign(stop_foot, n_in, "red_yellow_green", dz=3.5, height=0.9, kind="traffic_light",
                               width=0.3)
                regulation = b.ll.TrafficLight(b._id("regulatory"), b.ll.AttributeMap(
                    {"type": "regulatory_element", "subtype": "traffic_light"}), [light], stop)
                lane_in.addRegulatoryElement(regulation)
                b.map.add(regulation)
            else:
                stem = not any(np.allclose(-a, x) for x in arms)
                b.sign(stop_foot, n_in, "de206" if stem else "de306")
        else:
            b.sign(c + (J + 20.0) * a - lamp * n_in, n_in, "de103")
    _corner_curbs(b, c, arms)


def _corner_curbs(b, c, arms):
    """Curbstones around the junction: arcs between perpendicular arms, straight across a missing arm."""
    J, off = JUNCTION_HALF_M, LANE_WIDTH_M + CURB_OFFSET_M
    for k, a in enumerate(arms):
        nxt = arms[(k + 1) % len(arms)]
        if len(arms) > 2 and float(np.cross(a, nxt)) > 0.5:
            o = c + J * (a + nxt)
            b.line(_arc(o, c + J * a + off * nxt, c + J * nxt + off * a, False, 6), "curbstone", "high")
    if len(arms) == 3:
        missing = [m for m in (np.array(v, dtype=float) for v in ((1, 0), (0, 1), (-1, 0), (0, -1)))
                   if not any(np.allclose(m, x) for x in arms)][0]
        side = _rot90(missing)
        b.line(_straight(c + J * side + off * missing, c - J * side + off * missing), "curbstone", "high")
    if len(arms) == 2:
        a, bb = arms
        o = c + J * (a + bb)
        inner = (c + J * a + off * bb, c + J * bb + off * a)
        outer = (c + J * a - off * bb, c + J * bb - off * a)
        left = float(np.cross(-a, bb)) > 0.0
        b.line(_arc(o, inner[0], inner[1], left, 6), "curbstone", "high")
        b.line(_arc(o, outer[0], outer[1], left, 10), "curbstone", "high")


def build_town():
    """The town as a lanelet2 LaneletMap (map-frame metres)."""
    b = _Builder()
    incoming = {}
    J = JUNCTION_HALF_M
    for y in STREETS_Y_M:
        for x0, x1 in zip(STREETS_X_M[:-1], STREETS_X_M[1:]):
            _street_segment(b, np.array([x0 + J, y]), np.array([x1 - J, y]), incoming)
    for x in STREETS_X_M:
        for y0, y1 in zip(STREETS_Y_M[:-1], STREETS_Y_M[1:]):
            _street_segment(b, np.array([x, y0 + J]), np.array([x, y1 - J]), incoming)
    for x in STREETS_X_M:
        for y in STREETS_Y_M:
            _junction(b, np.array([x, y]), incoming)
    return b.finish()


def write_town(osm_path, yaml_path=None, elevation_path=None):
    """Writes the town as Lanelet2 OSM (through lanelet2.io.write), optionally as YAML and its profile."""
    import lanelet2.io
    import lanelet2.projection
    import yaml
    projector = lanelet2.projection.UtmProjector(lanelet2.io.Origin(ORIGIN[0], ORIGIN[1]))
    lanelet2.io.write(str(osm_path), build_town(), projector)
    if yaml_path is not None:
        from dkff_localization.hd_map.loader import load_map
        from dkff_localization.hd_map.yaml_loader import save_yaml
        save_yaml(load_map(str(osm_path), "utm", ORIGIN), str(yaml_path))
    if elevation_path is not None:
        with open(elevation_path, "w") as f:
            f.write("# The demo town's hills (dkff_localization.sim.elevation dict), generated by make_demo_town.\n")
            yaml.safe_dump(town_elevation(), f, sort_keys=False, default_flow_style=None)
