"""Detection quality and speed of the lane-marking detector on rendered images (scripts/benchmark_detector).

Frames are rendered along a simulated drive (sim.render), the C++ detector runs on them through the
`detector_benchmark` binary (CPU time per frame, detections as CSV), and the detections are scored against the
rendered ground truth:
  recall     - of the painted pieces within `range_m` depth, at least half unoccluded, `min_length_px` long
               and `min_width_px` wide (at one end) in the image, the fraction whose unoccluded part detections
               cover over at least half its length (within 3 px and 3 deg where detection and piece overlap);
  false rate - of the detections, the fraction of which less than 70 % lies on any painted piece;
  errors     - lateral (perpendicular) distance of detection endpoints to the true centre line, and the distance
               of each detection endpoint to the nearest true piece end (dashes, stop lines, occlusion edges).
"""
import json
import os
import re
import subprocess

import cv2
import numpy as np

from dkff_localization.sim.camera import clip_segment_to_box

TOL_PX, ANGLE_TOL_RAD = 3.0, np.radians(3.0)


def _clip_depth(p0, p1, z0, z1, max_z):
    """The part of an image segment whose 3D depth is <= max_z (inverse depth is linear in the image)."""
    if min(z0, z1) > max_z:
        return None
    if max(z0, z1) <= max_z:
        return p0, p1
    s = (1.0 / max_z - 1.0 / z0) / (1.0 / z1 - 1.0 / z0)
    q = p0 + s * (p1 - p0)
    return (p0, q) if z0 <= max_z else (q, p1)


def _clip_box(p0, p1, w, h):
    return clip_segment_to_box(p0, p1, [0.0, 0.0], [w - 1.0, h - 1.0])


def _point_segment_distance(pts, a, b):
    d = b - a
    L2 = max(float(d @ d), 1e-12)
    t = np.clip(((pts - a) @ d) / L2, 0.0, 1.0)
    return np.linalg.norm(pts - (a + t[:, None] * d), axis=1)


def _angle(d1, d2):
    c = abs(float(d1 @ d2)) / max(np.linalg.norm(d1) * np.linalg.norm(d2), 1e-12)
    return float(np.arccos(min(c, 1.0)))


def score_frame(truth, detections, width, height, range_m=30.0, min_length_px=25.0, min_width_px=2.0):
    """(counted truth pieces, recalled, detections, false ones, lateral errors, endpoint errors) of one frame."""
    pieces = [(np.array(t["p0"]), np.array(t["p1"])) for t in truth]
    counted = []
    for t in truth:
        seg = _clip_depth(np.array(t["p0"]), np.array(t["p1"]), t["depth0"], t["depth1"], range_m)
        seg = seg and _clip_box(seg[0], seg[1], width, height)
        if (seg and np.linalg.norm(seg[1] - seg[0]) >= min_length_px and t["visible_fraction"] >= 0.5 and
                max(t["width_px"]) >= min_width_px):
            counted.append((seg[0], seg[1], np.array(t["p0"]), np.array(t["p1"]), np.array(t["visible"])))
    samples = np.linspace(0.0, 1.0, 21)[:, None]
    false, lateral, endpoint = 0, [], []
    for q0, q1 in detections:
        pts = q0 + samples * (q1 - q0)
        on = np.zeros(len(pts), bool)
        best = None
        for a, b in pieces:
            if np.linalg.norm(b - a) < 1e-6 or _angle(q1 - q0, b - a) > 2 * ANGLE_TOL_RAD:
                continue
            near = _point_segment_distance(pts, a, b) <= TOL_PX + 2.0
            on |= near
            if near.any():
                n = np.array([-(b - a)[1], (b - a)[0]]) / np.linalg.norm(b - a)
                lat = [abs(float((q - a) @ n)) for q in (q0, q1)]
                if best is None or sum(lat) < sum(best[0]):
                    best = (lat, a, b)
        if on.mean() < 0.7:
            false += 1
            continue
        if best is not None:
            lateral.extend(best[0])
        ends = [p for a, b in pieces for p in (a, b)]
        for q in (q0, q1):
            endpoint.append(min(float(np.linalg.norm(q - e)) for e in ends))
    recalled = 0
    for a, b, t0, t1, vis in counted:
        L = np.linalg.norm(b - a)
        d = (b - a) / L
        n = np.array([-d[1], d[0]])
        covered = np.zeros(50, bool)
        grid = (np.arange(50) + 0.5) / 50 * L
        # Only the unoccluded part of the piece can be covered: its visibility samples along t0 -> t1.
        at = ((a + grid[:, None] * d - t0) @ (t1 - t0)) / max(float((t1 - t0) @ (t1 - t0)), 1e-12)
        seen = vis[np.clip(np.round(at * (len(vis) - 1)).astype(int), 0, len(vis) - 1)]
        for q0, q1 in detections:
            if _angle(q1 - q0, b - a) > ANGLE_TOL_RAD:
                continue
            # Within 3 px where the detection overlaps the piece: a detection that runs on along a gently curved
            # polyline drifts off this piece's line beyond its end, which says nothing about this piece.
            (s0, l0), (s1, l1) = sorted(((float((q - a) @ d), float((q - a) @ n)) for q in (q0, q1)))
            lo, hi = max(s0, 0.0), min(s1, L)
            if hi < lo or s1 - s0 < 1e-9:
                continue
            if max(abs(l0 + (l1 - l0) * (x - s0) / (s1 - s0)) for x in (lo, hi)) > TOL_PX:
                continue
            covered |= (grid >= lo - 1.0) & (grid <= hi + 1.0)
        recalled += (covered & seen).sum() >= 0.5 * max(seen.sum(), 1)
    return len(counted), recalled, len(detections), false, lateral, endpoint


def write_camera(path, K, D, rectify):
    fs = cv2.FileStorage(path, cv2.FILE_STORAGE_WRITE)
    fs.write("K", np.asarray(K, float))
    fs.write("D", np.asarray(D if D is not None else np.zeros(5), float).reshape(1, -1))
    fs.write("R", np.eye(3))
    P = np.zeros((3, 4))
    P[:, :3] = K
    fs.write("P", P)
    fs.write("rectify", int(bool(rectify)))
    fs.release()


def render_frames(scenario, out_dir, frames, spacing_s, width, height, D=None, seed=1, start_s=2.0,
                  detector_params=None):
    """Renders `frames` images every `spacing_s` s of the drive; writes PNGs, truth.json, camera.yml and the
    detector's parameters detector.yml (the camera's mounting, then `detector_params` {key: number})."""
    from dkff_localization.sim.render import CameraRenderer
    from dkff_localization.sim.sensors import base_pose
    os.makedirs(out_dir, exist_ok=True)
    cam = scenario.sensor("camera")
    scale = width / cam.camera.width
    K = cam.camera.K.copy()
    K[:2] *= scale
    renderer = CameraRenderer(scenario.hd_map, width, height, K, D=D, seed=seed)
    truth, files = [], []
    for k in range(frames):
        t = start_s + k * spacing_s
        st = scenario.trajectory.state(t)
        img, tr = renderer.render(cam.pose(st), base_pose(st), t, k)
        f = os.path.join(out_dir, f"frame_{k:04d}.png")
        cv2.imwrite(f, img)
        files.append(f)
        truth.append([{**p, "p0": [float(x) for x in p["p0"]], "p1": [float(x) for x in p["p1"]]} for p in tr])
    with open(os.path.join(out_dir, "truth.json"), "w") as fh:
        json.dump({"width": width, "height": height, "frames": truth}, fh)
    write_camera(os.path.join(out_dir, "camera.yml"), K, D, D is not None)
    # The detector's paint-width test: the camera's height above the road (base_link) and its pitch (down > 0).
    fs = cv2.FileStorage(os.path.join(out_dir, "detector.yml"), cv2.FILE_STORAGE_WRITE)
    params = {"camera_height": float(cam.mount.t[2]), "camera_pitch": float(np.arcsin(-cam.mount.R[2, 0]))}
    params.update(detector_params or {})
    for key, value in params.items():
        fs.write(key, float(value))
    fs.release()
    return files


def run_detector(binary, out_dir, files, repeat=3):
    """CPU per frame (min, median, max) [ms], the detections per frame: [[(q0, q1), ...], ...], and the segments
    the paint-width and the width-change tests dropped."""
    csv = os.path.join(out_dir, "detections.csv")
    params = os.path.join(out_dir, "detector.yml")
    out = subprocess.run([binary, "--camera", os.path.join(out_dir, "camera.yml"), "--repeat", str(repeat),
                          "--csv", csv] + (["--params", params] if os.path.exists(params) else []) + files,
                         check=True, capture_output=True, text=True).stdout
    m = re.search(r"min ([\d.]+)\s+median ([\d.]+)\s+max ([\d.]+)", out)
    cpu = tuple(float(x) for x in m.groups())
    w = re.search(r"rejected by paint width (\d+)", out)
    rejected = int(w.group(1)) if w else 0
    c = re.search(r"rejected by width change (\d+)", out)
    rejected_change = int(c.group(1)) if c else 0
    dets = [[] for _ in files]
    data = np.atleast_2d(np.loadtxt(csv, delimiter=",", skiprows=1)) if os.path.getsize(csv) > 60 else np.zeros((0, 10))
    for row in data:
        if row.size:
            dets[int(row[0])].append((row[3:5].copy(), row[5:7].copy()))
    return cpu, dets, rejected, rejected_change


def evaluate(scenario, binary, out_dir, frames=40, spacing_s=1.5, width=1280, height=720, D=None, seed=1,
             start_s=2.0, detector_params=None):
    files = render_frames(scenario, out_dir, frames, spacing_s, width, height, D=D, seed=seed, start_s=start_s,
                          detector_params=detector_params)
    with open(os.path.join(out_dir, "truth.json")) as fh:
        truth = json.load(fh)["frames"]
    cpu, dets, rejected, rejected_change = run_detector(binary, out_dir, files)
    tot = np.zeros(4, int)
    lateral, endpoint = [], []
    for tr, dt in zip(truth, dets):
        c, r, n, f, lat, end = score_frame(tr, dt, width, height)
        tot += (c, r, n, f)
        lateral += lat
        endpoint += end
    return {"frames": frames, "cpu_ms": cpu, "rejected_width": rejected, "rejected_change": rejected_change, "truth": int(tot[0]),
            "recalled": int(tot[1]), "detections": int(tot[2]), "false": int(tot[3]),
            "recall": tot[1] / max(tot[0], 1), "false_rate": tot[3] / max(tot[2], 1),
            "lateral_px": (float(np.median(lateral)) if lateral else float("nan"),
                           float(np.percentile(lateral, 95)) if lateral else float("nan")),
            "endpoint_px": (float(np.median(endpoint)) if endpoint else float("nan"),
                            float(np.percentile(endpoint, 90)) if endpoint else float("nan"))}
