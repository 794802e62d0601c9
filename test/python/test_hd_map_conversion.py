"""HdMapData <-> dkff_localization/HdMap and the rviz MarkerArray of the map."""
import io

import numpy as np
import rospy
from visualization_msgs.msg import Marker

from dkff_localization.hd_map import HdMapData, Landmark, Polyline
from dkff_localization.hd_map.conversion import from_msg, to_markers, to_msg
from dkff_localization.msg import HdMap


def sample_map():
    return HdMapData("local_cartesian", 48.1, 11.5, 520.0, [
        Polyline(2 ** 63 + 5, "line_thin", "dashed", [[0.0, 0.0, 1.0], [10.0, 0.5, 1.25], [20.0, 1.5, 1.5]]),
        Polyline(12, "stop_line", "", [[5.0, -2.0, 0.0], [5.0, 2.0, 0.0]]),
        Polyline(13, "line_thin", "solid", [[7.0, 7.0, 7.0]]),
    ], [
        Landmark(501, "traffic_sign", "de205", [3.0, 4.0, 2.5]),
        Landmark(502, "pole", "", [8.0, -4.0, 0.0]),
    ])


def test_message_round_trip_keeps_ids_types_points_and_projection():
    original = sample_map()
    msg = to_msg(original, "map", rospy.Time(12, 5))
    assert (msg.header.frame_id, msg.header.stamp) == ("map", rospy.Time(12, 5))
    assert (msg.projection, msg.origin_latitude, msg.origin_longitude, msg.origin_altitude) == \
        ("local_cartesian", 48.1, 11.5, 520.0)
    # Through the wire format, as a subscriber receives it.
    buffer = io.BytesIO()
    msg.serialize(buffer)
    received = HdMap()
    received.deserialize(buffer.getvalue())
    back = from_msg(received)
    assert [(p.id, p.type, p.subtype) for p in back.polylines] == \
        [(p.id, p.type, p.subtype) for p in original.polylines]
    for a, b in zip(back.polylines, original.polylines):
        np.testing.assert_array_equal(a.points, b.points)
    assert [(m.id, m.type, m.subtype) for m in back.landmarks] == \
        [(m.id, m.type, m.subtype) for m in original.landmarks]
    np.testing.assert_array_equal(back.landmarks[0].position, [3.0, 4.0, 2.5])
    assert (back.projection, back.origin_altitude) == ("local_cartesian", 520.0)


def test_empty_map_converts_to_an_empty_message():
    msg = to_msg(HdMapData("utm", 49.0, 8.4, 0.0), "world")
    assert msg.header.frame_id == "world" and not msg.polylines and not msg.landmarks
    markers = to_markers(HdMapData(), "world").markers
    assert [m.action for m in markers] == [Marker.DELETEALL]


def test_markers_draw_lines_by_type_and_labelled_landmarks_in_the_map_frame():
    hd_map = sample_map()
    markers = to_markers(hd_map, "map").markers
    assert markers[0].action == Marker.DELETEALL  # a restarted server replaces, not adds to, old markers
    drawn = markers[1:]
    assert all(m.header.frame_id == "map" and m.action == Marker.ADD for m in drawn)
    assert len({(m.ns, m.id) for m in drawn}) == len(drawn)  # rviz keys markers by (ns, id)

    lines = [m for m in drawn if m.ns.startswith("polyline/")]
    assert [m.type for m in lines] == [Marker.LINE_STRIP, Marker.LINE_STRIP, Marker.POINTS]
    assert [m.ns for m in lines] == ["polyline/line_thin", "polyline/stop_line", "polyline/line_thin"]
    for marker, polyline in zip(lines, hd_map.polylines):
        np.testing.assert_array_equal([(p.x, p.y, p.z) for p in marker.points], polyline.points)
        assert marker.scale.x > 0.0 and marker.color.a > 0.0
    thin, stop = lines[0].color, lines[1].color
    assert (thin.r, thin.g, thin.b) != (stop.r, stop.g, stop.b)  # coloured by type
    assert (lines[0].color.r, lines[0].color.g, lines[0].color.b) == (lines[2].color.r, lines[2].color.g,
                                                                      lines[2].color.b)

    shapes = [m for m in drawn if m.ns.startswith("landmark/")]
    labels = [m for m in drawn if m.ns == "landmark_label"]
    assert [m.ns for m in shapes] == ["landmark/traffic_sign", "landmark/pole"]
    assert all(m.type in (Marker.CUBE, Marker.CYLINDER, Marker.SPHERE) for m in shapes)
    assert (shapes[0].pose.position.x, shapes[0].pose.position.y, shapes[0].pose.position.z) == (3.0, 4.0, 2.5)
    assert all(m.scale.x > 0 and m.scale.y > 0 and m.scale.z > 0 for m in shapes)
    assert [m.type for m in labels] == [Marker.TEXT_VIEW_FACING] * 2
    assert [m.text for m in labels] == ["traffic_sign de205 #501", "pole #502"]
    assert labels[0].pose.position.z > shapes[0].pose.position.z and labels[0].scale.z > 0.0
