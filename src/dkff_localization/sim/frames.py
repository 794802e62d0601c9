"""Rotations, rigid transforms and sensor mounts (REP-103: x forward, y left, z up; optical z forward)."""
import numpy as np

# camera (body-like) <- camera_optical: optical x right = -y, y down = -z, z forward = x.
R_CAMERA_OPTICAL = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])


def rot_x(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rpy_matrix(roll, pitch, yaw):
    """ROS fixed-axis roll-pitch-yaw: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    return rot_z(yaw) @ rot_y(pitch) @ rot_x(roll)


def vehicle_rotation(yaw_rad, alpha_rad):
    """R_map_base = Rz(yaw) Ry(-alpha): alpha is the climb angle, nose up positive (ROS pitch = -alpha)."""
    return rot_z(yaw_rad) @ rot_y(-alpha_rad)


def quaternion_xyzw(R):
    """Unit quaternion (x, y, z, w) of a rotation matrix, w >= 0 (Shepperd's method for stability)."""
    m = np.asarray(R, dtype=float)
    tr = np.trace(m)
    if tr > 0.0:
        s = 2.0 * np.sqrt(tr + 1.0)
        q = np.array([(m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, 0.25 * s])
    else:
        i = int(np.argmax(np.diag(m)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * np.sqrt(1.0 + m[i, i] - m[j, j] - m[k, k])
        q = np.zeros(4)
        q[i] = 0.25 * s
        q[j] = (m[j, i] + m[i, j]) / s
        q[k] = (m[k, i] + m[i, k]) / s
        q[3] = (m[k, j] - m[j, k]) / s
    q /= np.linalg.norm(q)
    return q if q[3] >= 0.0 else -q


class Transform:
    """p_parent = R p_child + t."""

    def __init__(self, R=None, t=None):
        self.R = np.eye(3) if R is None else np.asarray(R, dtype=float)
        self.t = np.zeros(3) if t is None else np.asarray(t, dtype=float)

    def __mul__(self, other):
        return Transform(self.R @ other.R, self.R @ other.t + self.t)

    def inverse(self):
        return Transform(self.R.T, -self.R.T @ self.t)

    def apply(self, p):
        """Maps child-frame points (3,) or (N, 3) into the parent frame."""
        return np.asarray(p, dtype=float) @ self.R.T + self.t

    def apply_inverse(self, p):
        """Maps parent-frame points into the child frame: R^T (p - t)."""
        return (np.asarray(p, dtype=float) - self.t) @ self.R


def mount_from_dict(d, where="mount"):
    """A base_link -> sensor transform from {"xyz": [x, y, z] (m), "rpy": [roll, pitch, yaw] (rad)}."""
    d = d or {}
    xyz = np.asarray(d.get("xyz", [0.0, 0.0, 0.0]), dtype=float)
    rpy = np.asarray(d.get("rpy", [0.0, 0.0, 0.0]), dtype=float)
    if xyz.shape != (3,) or rpy.shape != (3,) or not (np.all(np.isfinite(xyz)) and np.all(np.isfinite(rpy))):
        raise ValueError(f"{where}: xyz and rpy must be three finite numbers each")
    return Transform(rpy_matrix(*rpy), xyz)
