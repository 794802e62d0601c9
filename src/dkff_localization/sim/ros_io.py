"""Simulator measurement records -> ROS messages (the topic contract of docs/NODE.md and docs/SIMULATOR.md)."""
import numpy as np
import rospy
from geometry_msgs.msg import Point, Quaternion, TransformStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import CameraInfo, Imu, NavSatFix, NavSatStatus

from dkff_localization.msg import (ImageLine, ImageLineArray, ImagePoint, ImagePointArray, PointDetection,
                                   PointDetectionArray, RoadHeight, SteeringAngle)

from .frames import quaternion_xyzw, rot_z

UNMEASURED_VARIANCE = 1e6   # covariance entry of a component a message carries but the sensor does not measure


def ros_time(stamp_s):
    """rospy.Time of a time in seconds, rounded to the nanosecond (from_sec truncates 1003.8 to ...799999999)."""
    return rospy.Time(0, int(round(stamp_s * 1e9)))


def _header(msg, stamp, frame_id):
    msg.header.stamp = ros_time(stamp)
    msg.header.frame_id = frame_id
    return msg


def _quaternion(R):
    return Quaternion(*quaternion_xyzw(R))


def nav_sat_fix(m, stamp):
    msg = _header(NavSatFix(), stamp, m.frame_id)
    msg.status.status, msg.status.service = NavSatStatus.STATUS_FIX, NavSatStatus.SERVICE_GPS
    msg.latitude, msg.longitude, msg.altitude = m.data["latitude"], m.data["longitude"], m.data["altitude"]
    msg.position_covariance = list(np.asarray(m.data["covariance"], dtype=float).ravel())
    msg.position_covariance_type = NavSatFix.COVARIANCE_TYPE_DIAGONAL_KNOWN
    return msg


def wheel_odometry(m, stamp):
    """Odometry in odom: the dead-reckoned planar pose, twist (v, yaw rate) in base_link."""
    d = m.data
    msg = _header(Odometry(), stamp, m.frame_id)
    msg.child_frame_id = d["child_frame_id"]
    x, y, yaw = d["pose"]
    msg.pose.pose.position.x, msg.pose.pose.position.y = x, y
    msg.pose.pose.orientation = _quaternion(rot_z(yaw))
    pv = d["pose_variance"]
    msg.pose.covariance = list(np.diag([pv[0], pv[1], UNMEASURED_VARIANCE, UNMEASURED_VARIANCE,
                                        UNMEASURED_VARIANCE, pv[2]]).ravel())
    msg.twist.twist.linear.x, msg.twist.twist.angular.z = d["speed"], d["yaw_rate"]
    tv = d["twist_variance"]
    msg.twist.covariance = list(np.diag([tv[0], UNMEASURED_VARIANCE, UNMEASURED_VARIANCE, UNMEASURED_VARIANCE,
                                         UNMEASURED_VARIANCE, tv[1]]).ravel())
    return msg


def odom_transform(m, stamp):
    msg = _header(TransformStamped(), stamp, m.frame_id)
    msg.child_frame_id = m.data["child_frame_id"]
    x, y, yaw = m.data["pose"]
    msg.transform.translation.x, msg.transform.translation.y = x, y
    msg.transform.rotation = _quaternion(rot_z(yaw))
    return msg


def imu(m, stamp):
    d = m.data
    msg = _header(Imu(), stamp, m.frame_id)
    msg.orientation.w = 1.0                # a valid quaternion, but flagged unknown:
    msg.orientation_covariance[0] = -1.0   # REP-145: no orientation estimate
    msg.angular_velocity.x, msg.angular_velocity.y, msg.angular_velocity.z = d["angular_velocity"]
    msg.linear_acceleration.x, msg.linear_acceleration.y, msg.linear_acceleration.z = d["linear_acceleration"]
    msg.angular_velocity_covariance = list(np.eye(3).ravel() * d["angular_velocity_variance"])
    msg.linear_acceleration_covariance = list(np.eye(3).ravel() * d["linear_acceleration_variance"])
    return msg


def steering_angle(m, stamp):
    msg = _header(SteeringAngle(), stamp, m.frame_id)
    msg.angle, msg.variance = m.data["angle"], m.data["variance"]
    return msg


def road_height(m, stamp):
    msg = _header(RoadHeight(), stamp, m.frame_id)
    msg.distance, msg.height, msg.variance = m.data["distance"], m.data["height"], m.data["variance"]
    return msg


def point_detections(m, stamp):
    msg = _header(PointDetectionArray(), stamp, m.frame_id)
    msg.detections = [PointDetection(map_id=d["map_id"], position=Point(*d["position"]),
                                     covariance=list(np.asarray(d["covariance"]).ravel())) for d in m.data["detections"]]
    return msg


def camera_info(m, stamp):
    cam = m.data["camera"]
    msg = _header(CameraInfo(), stamp, m.frame_id)
    msg.width, msg.height = cam.width, cam.height
    msg.distortion_model = "plumb_bob"
    msg.D = [0.0] * 5
    msg.K = list(cam.K.ravel())
    msg.R = list(np.eye(3).ravel())
    msg.P = [cam.fx, 0.0, cam.cx, 0.0, 0.0, cam.fy, cam.cy, 0.0, 0.0, 0.0, 1.0, 0.0]
    return msg


def image_points(m, stamp):
    msg = _header(ImagePointArray(), stamp, m.frame_id)
    msg.points = [ImagePoint(map_id=p["map_id"], u=p["uv"][0], v=p["uv"][1],
                             covariance=list(np.asarray(p["covariance"]).ravel())) for p in m.data["points"]]
    return msg


def image_lines(m, stamp):
    msg = _header(ImageLineArray(), stamp, m.frame_id)
    msg.lines = [ImageLine(map_id=ln["map_id"], rho=ln["rho"], gamma=ln["gamma"],
                           covariance=list(np.asarray(ln["covariance"]).ravel()),
                           endpoints=list(ln["endpoints"])) for ln in m.data["lines"]]
    return msg


def ground_truth(m, stamp):
    d = m.data
    msg = _header(Odometry(), stamp, m.frame_id)
    msg.child_frame_id = d["child_frame_id"]
    p = d["state"].position
    msg.pose.pose.position.x, msg.pose.pose.position.y, msg.pose.pose.position.z = p
    msg.pose.pose.orientation = _quaternion(d["rotation"])
    msg.twist.twist.linear.x, msg.twist.twist.linear.y, msg.twist.twist.linear.z = d["linear"]
    msg.twist.twist.angular.x, msg.twist.twist.angular.y, msg.twist.twist.angular.z = d["angular"]
    return msg


def static_transform(parent, child, transform, stamp):
    msg = _header(TransformStamped(), stamp, parent)
    msg.child_frame_id = child
    msg.transform.translation.x, msg.transform.translation.y, msg.transform.translation.z = transform.t
    msg.transform.rotation = _quaternion(transform.R)
    return msg
