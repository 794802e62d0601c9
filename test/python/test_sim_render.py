"""Camera renderer: paint pieces with their width and dash pattern, deterministic images, truth in view."""
import numpy as np

from dkff_localization.hd_map.model import HdMapData, Polyline
from dkff_localization.sim.frames import R_CAMERA_OPTICAL, Transform, rpy_matrix
from dkff_localization.sim.render import CameraRenderer
from dkff_localization.sim.render_scene import DASH_GAP_M, DASH_PAINT_M, marking_pieces

K = np.array([[200.0, 0.0, 160.0], [0.0, 200.0, 90.0], [0.0, 0.0, 1.0]])


def road_map():
    x = np.linspace(0.0, 60.0, 7)
    solid = Polyline(1, "line_thin", "solid", np.column_stack([x, np.full(7, 1.75), np.zeros(7)]))
    dashed = Polyline(2, "line_thin", "dashed", np.column_stack([x, np.full(7, -1.75), np.zeros(7)]))
    stop = Polyline(3, "stop_line", "", np.array([[20.0, -1.75, 0.0], [20.0, 1.75, 0.0]]))
    curb = Polyline(4, "curbstone", "high", np.column_stack([x, np.full(7, 5.0), np.zeros(7)]))
    return HdMapData("utm", 49.0, 8.4, 0.0, [solid, dashed, stop, curb], [])


def poses():
    base = Transform(np.eye(3), np.zeros(3))
    cam = base * Transform(rpy_matrix(0.0, 0.05, 0.0), np.array([1.5, 0.0, 1.4])) * Transform(R_CAMERA_OPTICAL)
    return cam, base


def test_pieces_have_the_real_width_and_dash_pattern():
    ids, a, b, w = marking_pieces(road_map())
    assert set(ids.tolist()) == {1, 2, 3}            # curbstones are not paint
    dashes = np.flatnonzero(ids == 2)
    lengths = np.linalg.norm(b[dashes] - a[dashes], axis=1)
    starts = np.sort(a[dashes, 0])
    # 60 m of 3 m paint every 9 m, split at the polyline's vertices every 10 m
    assert abs(lengths.sum() - 7 * DASH_PAINT_M) < 1e-9
    assert np.all(np.isin(np.round(starts[starts % (DASH_PAINT_M + DASH_GAP_M) < 1e-9], 6), np.arange(0, 60, 9)))
    assert np.allclose(w[ids == 1], 0.12) and np.allclose(w[ids == 3], 0.30)
    assert abs(np.linalg.norm(b[ids == 1] - a[ids == 1], axis=1).sum() - 60.0) < 1e-9


def test_rendering_is_deterministic_by_seed_and_paints_the_truth():
    cam, base = poses()
    r1 = CameraRenderer(road_map(), 320, 180, K, seed=3, vehicles=False)
    r2 = CameraRenderer(road_map(), 320, 180, K, seed=3, vehicles=False)
    img1, truth = r1.render(cam, base, 1.0, 10)
    img2, _ = r2.render(cam, base, 1.0, 10)
    assert img1.dtype == np.uint8 and img1.shape == (180, 320)
    assert np.array_equal(img1, img2)
    other, _ = CameraRenderer(road_map(), 320, 180, K, seed=4, vehicles=False).render(cam, base, 1.0, 10)
    assert not np.array_equal(img1, other)
    # Truth pieces in view are brighter than the asphalt beside them.
    near = [t for t in truth if t["id"] == 1 and min(t["depth0"], t["depth1"]) < 12 and t["visible_fraction"] == 1]
    assert near
    p = 0.5 * (np.array(near[0]["p0"]) + np.array(near[0]["p1"]))
    u, v = int(round(p[0])), int(round(p[1]))
    if 0 <= u < 320 and 0 <= v < 180:
        assert int(img1[v, u]) > int(np.median(img1[v])) + 20


def test_distorted_images_differ_and_keep_rectified_truth():
    cam, base = poses()
    D = [-0.28, 0.09, 0.0008, -0.0005, 0.0]
    plain, truth = CameraRenderer(road_map(), 320, 180, K, seed=1, vehicles=False).render(cam, base, 0.0, 0)
    raw, truth_d = CameraRenderer(road_map(), 320, 180, K, D=D, seed=1, vehicles=False).render(cam, base, 0.0, 0)
    assert raw.shape == plain.shape and not np.array_equal(raw, plain)
    # The truth is in the rectified image either way.
    common = {(t["id"], round(t["depth0"], 3)): t["p0"] for t in truth}
    matched = [np.allclose(common[(t["id"], round(t["depth0"], 3))], t["p0"], atol=1e-6)
               for t in truth_d if (t["id"], round(t["depth0"], 3)) in common]
    assert matched and all(matched)
