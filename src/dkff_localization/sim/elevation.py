"""Hills made of vertical clothoids, as a height field z = f(x, y) shared by the simulated road and the map.

A vertical alignment runs along a horizontal direction u (s = u . (x, y)). Along its own arc length l the
climb angle theta obeys dtheta/dl = c(l) with c = c0 + c1 l inside each piece (the paper's eq 2-4), so
ds/dl = cos(theta) and dz/dl = sin(theta). The height field is the sum of the alignments' heights; every
alignment is extended before its start and after its end with its first and last grade.

The dict form (from_dict / to_dict, also the `elevation` parameter of the simulator and the map server):
    {"alignments": [{"direction_deg": 0.0, "start_m": 0.0, "z0_m": 0.0, "grade0_pct": 0.0,
                     "elements": [ {"length_m": 20.0},                                    # tangent
                                   {"grade_pct": 8.0, "curvature": 0.0025, "transition_m": 10.0},
                                   {"length_m": 5.0, "c0": 0.001, "c1": -0.0001} ]}]} # raw clothoid
A vertical curve element bends the grade to grade_pct with |c| <= curvature [1/m], entering and leaving
through clothoids of transition_m (c ramps linearly): a sag when the grade rises, a crest when it falls.
"""
import numpy as np

_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(8)
_TABLE_STEP_M = 0.5   # knot spacing of the (l, s, z, theta) table; Hermite error ~1e-9 m at c <= 1/100
_MAX_ANGLE_RAD = np.radians(60.0)


class ElevationError(ValueError):
    """A profile dict that does not describe a valid vertical alignment."""


class ClothoidPiece:
    """c(l) = c0 + c1 l for 0 <= l <= length_m: curvature [1/m] linear in arc length [m]."""

    def __init__(self, length_m, c0, c1):
        self.length_m, self.c0, self.c1 = float(length_m), float(c0), float(c1)
        if not (np.isfinite(self.length_m) and self.length_m > 0.0):
            raise ElevationError(f"clothoid length must be > 0 m, got {length_m}")
        if not (np.isfinite(self.c0) and np.isfinite(self.c1)):
            raise ElevationError("clothoid c0 and c1 must be finite")

    def angle_change(self, l_m):
        return self.c0 * l_m + 0.5 * self.c1 * l_m * l_m


def vertical_curve(theta_from, theta_to, curvature, transition_m):
    """Clothoid-arc-clothoid pieces that turn the climb angle from theta_from to theta_to [rad]."""
    delta = theta_to - theta_from
    if curvature <= 0.0 or transition_m < 0.0:
        raise ElevationError("vertical curve needs curvature > 0 and transition_m >= 0")
    if abs(delta) < 1e-12:
        return []
    sign = 1.0 if delta > 0.0 else -1.0
    if transition_m == 0.0:
        return [ClothoidPiece(abs(delta) / curvature, sign * curvature, 0.0)]
    # Two ramps turn by c_peak * T together; the arc between them supplies the rest.
    c_peak = min(curvature, abs(delta) / transition_m)
    arc_m = abs(delta) / c_peak - transition_m
    pieces = [ClothoidPiece(transition_m, 0.0, sign * c_peak / transition_m)]
    if arc_m > 1e-9:
        pieces.append(ClothoidPiece(arc_m, sign * c_peak, 0.0))
    pieces.append(ClothoidPiece(transition_m, sign * c_peak, -sign * c_peak / transition_m))
    return pieces


class VerticalAlignment:
    """One 1D vertical profile along the horizontal unit direction (cos d, sin d)."""

    def __init__(self, direction_rad=0.0, start_m=0.0, z0_m=0.0, theta0_rad=0.0, pieces=()):
        self.direction_rad, self.start_m, self.z0_m = float(direction_rad), float(start_m), float(z0_m)
        self.theta0_rad = float(theta0_rad)
        self.pieces = list(pieces)
        self.unit = np.array([np.cos(self.direction_rad), np.sin(self.direction_rad)])
        self._tabulate()

    def _tabulate(self):
        """Integrates s(l), z(l) exactly enough (Gauss-Legendre per knot interval) into a knot table."""
        l_knots, s_knots, z_knots, th_knots = [0.0], [self.start_m], [self.z0_m], [self.theta0_rad]
        self._piece_start_l, self._piece_theta0 = [], []
        l_total, theta = 0.0, self.theta0_rad
        for piece in self.pieces:
            self._piece_start_l.append(l_total)
            self._piece_theta0.append(theta)
            n = max(1, int(np.ceil(piece.length_m / _TABLE_STEP_M)))
            edges = np.linspace(0.0, piece.length_m, n + 1)
            for a, b in zip(edges[:-1], edges[1:]):
                lq = 0.5 * (b - a) * _GAUSS_X + 0.5 * (a + b)
                thq = theta + piece.angle_change(lq)
                w = 0.5 * (b - a) * _GAUSS_W
                s_knots.append(s_knots[-1] + np.dot(w, np.cos(thq)))
                z_knots.append(z_knots[-1] + np.dot(w, np.sin(thq)))
                l_knots.append(l_total + b)
                th_knots.append(theta + piece.angle_change(b))
            theta += piece.angle_change(piece.length_m)
            l_total += piece.length_m
            if abs(theta) > _MAX_ANGLE_RAD:
                raise ElevationError(f"climb angle {np.degrees(theta):.1f} deg exceeds 60 deg")
        self.l_knots, self.s_knots = np.array(l_knots), np.array(s_knots)
        self.z_knots, self.theta_knots = np.array(z_knots), np.array(th_knots)
        self.length_m = l_total
        self.theta_end_rad = theta

    @property
    def end_m(self):
        return self.s_knots[-1]

    def curvature_at_l(self, l_m):
        """c(l) [1/m] per vertical arc length; 0 outside the pieces."""
        l_m = np.asarray(l_m, dtype=float)
        c = np.zeros_like(l_m)
        for piece, l0 in zip(self.pieces, self._piece_start_l):
            inside = (l_m >= l0) & (l_m <= l0 + piece.length_m)
            c = np.where(inside, piece.c0 + piece.c1 * (l_m - l0), c)
        return c

    def theta_at_l(self, l_m):
        l_m = np.asarray(l_m, dtype=float)
        theta = np.full_like(l_m, self.theta0_rad)
        for piece, l0, th0 in zip(self.pieces, self._piece_start_l, self._piece_theta0):
            local = np.clip(l_m - l0, 0.0, piece.length_m)
            theta = np.where(l_m >= l0, th0 + piece.angle_change(local), theta)
        return theta

    def l_of_s(self, s_m):
        """Arc length at horizontal position s (inside the table): Hermite with dl/ds = 1/cos(theta)."""
        return _hermite(self.s_knots, self.l_knots, 1.0 / np.cos(self.theta_knots), s_m)

    def evaluate(self, s_m):
        """Height z [m], climb angle theta [rad] and curvature c [1/m] at horizontal positions s [m]."""
        s_m = np.asarray(s_m, dtype=float)
        z = _hermite(self.s_knots, self.z_knots, np.tan(self.theta_knots), s_m)
        inside = (s_m >= self.s_knots[0]) & (s_m <= self.s_knots[-1])
        l_m = self.l_of_s(np.clip(s_m, self.s_knots[0], self.s_knots[-1]))
        theta = np.where(inside, self.theta_at_l(l_m), np.where(s_m < self.s_knots[0], self.theta0_rad,
                                                                 self.theta_end_rad))
        c = np.where(inside, self.curvature_at_l(l_m), 0.0)
        before, after = s_m < self.s_knots[0], s_m > self.s_knots[-1]
        z = np.where(before, self.z0_m + np.tan(self.theta0_rad) * (s_m - self.s_knots[0]), z)
        z = np.where(after, self.z_knots[-1] + np.tan(self.theta_end_rad) * (s_m - self.s_knots[-1]), z)
        return z, theta, c


def _hermite(xk, yk, dyk, x):
    """Cubic Hermite interpolation on knots xk (increasing) with slopes dyk; clamps x to the knot range."""
    x = np.clip(np.asarray(x, dtype=float), xk[0], xk[-1])
    if len(xk) < 2:
        return np.full_like(x, yk[0])
    i = np.clip(np.searchsorted(xk, x, side="right") - 1, 0, len(xk) - 2)
    h = xk[i + 1] - xk[i]
    t = (x - xk[i]) / h
    h00, h10 = 2 * t**3 - 3 * t**2 + 1, t**3 - 2 * t**2 + t
    h01, h11 = -2 * t**3 + 3 * t**2, t**3 - t**2
    return h00 * yk[i] + h10 * h * dyk[i] + h01 * yk[i + 1] + h11 * h * dyk[i + 1]


class ElevationProfile:
    """Sum of vertical alignments: height(x, y) [m], gradient and Hessian for the vehicle's climb angle."""

    def __init__(self, alignments=()):
        self.alignments = list(alignments)
        self._spec = None

    @classmethod
    def from_dict(cls, d):
        """Builds a profile from the documented dict (None or {} = flat)."""
        if not d:
            return cls()
        if not isinstance(d, dict) or not isinstance(d.get("alignments", []), list):
            raise ElevationError("elevation must be a dict with a list 'alignments'")
        alignments = [_alignment_from_dict(a, k) for k, a in enumerate(d.get("alignments", []))]
        profile = cls(alignments)
        profile._spec = d
        return profile

    def to_dict(self):
        return self._spec if self._spec is not None else {"alignments": []}

    def is_flat(self):
        return not self.alignments

    def height(self, x, y):
        """z [m] at map positions x, y [m] (arrays broadcast)."""
        x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        z = np.zeros(x.shape)
        for a in self.alignments:
            z = z + a.evaluate(a.unit[0] * x + a.unit[1] * y)[0]
        return z

    def __call__(self, x, y):
        return self.height(x, y)

    def gradient(self, x, y):
        """(dz/dx, dz/dy) at x, y; each alignment contributes tan(theta) along its direction."""
        x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        g = np.zeros(x.shape + (2,))
        for a in self.alignments:
            theta = a.evaluate(a.unit[0] * x + a.unit[1] * y)[1]
            g = g + np.tan(theta)[..., None] * a.unit
        return g

    def hessian(self, x, y):
        """Second derivatives of z: d(tan theta)/ds = c / cos^3(theta) along each direction."""
        x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        h = np.zeros(x.shape + (2, 2))
        for a in self.alignments:
            _, theta, c = a.evaluate(a.unit[0] * x + a.unit[1] * y)
            h = h + (c / np.cos(theta) ** 3)[..., None, None] * np.outer(a.unit, a.unit)
        return h


def _number(d, key, default, where):
    value = d.get(key, default)
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise ElevationError(f"{where}: '{key}' must be a number, got {value!r}") from None
    if not np.isfinite(value):
        raise ElevationError(f"{where}: '{key}' must be finite")
    return value


def _alignment_from_dict(a, k):
    where = f"elevation alignment {k}"
    if not isinstance(a, dict):
        raise ElevationError(f"{where}: must be a dict")
    theta = np.arctan(_number(a, "grade0_pct", 0.0, where) / 100.0)
    pieces = []
    for j, e in enumerate(a.get("elements", []) or []):
        w = f"{where} element {j}"
        if not isinstance(e, dict):
            raise ElevationError(f"{w}: must be a dict")
        if "grade_pct" in e:
            target = np.arctan(_number(e, "grade_pct", 0.0, w) / 100.0)
            new = vertical_curve(theta, target, _number(e, "curvature", 0.0, w),
                                 _number(e, "transition_m", 0.0, w))
        elif "length_m" in e:
            new = [ClothoidPiece(_number(e, "length_m", 0.0, w), _number(e, "c0", 0.0, w),
                                 _number(e, "c1", 0.0, w))]
        else:
            raise ElevationError(f"{w}: needs 'grade_pct' (vertical curve) or 'length_m' (tangent/clothoid)")
        for p in new:
            theta += p.angle_change(p.length_m)
        pieces.extend(new)
    return VerticalAlignment(np.radians(_number(a, "direction_deg", 0.0, where)), _number(a, "start_m", 0.0, where),
                             _number(a, "z0_m", 0.0, where), np.arctan(_number(a, "grade0_pct", 0.0, where) / 100.0),
                             pieces)
