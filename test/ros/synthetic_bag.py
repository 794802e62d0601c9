"""Writes a small bag of a known drive (GPS, wheel odometry, IMU) for the bag checker: a fresh clone has no
recorded data, and a known trajectory gives a ground truth to compare the localizer's final position with."""
import math

import numpy as np
import rosbag
import rospy
from nav_msgs.msg import Odometry
from sensor_msgs.msg import Imu, NavSatFix, NavSatStatus

from dkff_test_helpers import enu_to_geodetic

ORIGIN = (49.0, 8.4, 100.0)        # local_cartesian origin [deg, deg, m]
GPS_LEVER_ARM = (1.0, 0.0, 1.5)    # [m] base_link -> gps (the test launch publishes it on /tf_static)
GPS_SIGMA_M = 0.3
START_S = 1000.0


def truth(t_s, speed_mps=5.0, radius_m=25.0):
    """Pose (x, y, yaw) and rates of a circle driven counter-clockwise from the origin, heading east."""
    w = speed_mps / radius_m
    yaw = w * t_s
    return radius_m * math.sin(yaw), radius_m * (1.0 - math.cos(yaw)), yaw, speed_mps, w


def write(path, duration_s=30.0, seed=1):
    """Writes the bag; returns the true final base_link position (x, y, z) in the map frame."""
    rng = np.random.RandomState(seed)
    with rosbag.Bag(path, "w") as bag:
        n_imu = int(duration_s * 100)
        for k in range(n_imu + 1):
            t = k * 0.01
            stamp = rospy.Time.from_sec(START_S + t)
            x, y, yaw, v, w = truth(t)
            imu = Imu()
            imu.header.stamp = stamp
            imu.header.frame_id = "imu"
            imu.orientation_covariance[0] = -1.0
            imu.angular_velocity.z = w + rng.normal(0.0, 0.002)
            imu.angular_velocity.x = rng.normal(0.0, 0.002)
            imu.angular_velocity.y = rng.normal(0.0, 0.002)
            imu.angular_velocity_covariance = [4e-6, 0, 0, 0, 4e-6, 0, 0, 0, 4e-6]
            imu.linear_acceleration.x = rng.normal(0.0, 0.05)
            imu.linear_acceleration.y = v * w + rng.normal(0.0, 0.05)  # centripetal
            imu.linear_acceleration.z = 9.80665 + rng.normal(0.0, 0.05)
            imu.linear_acceleration_covariance = [2.5e-3, 0, 0, 0, 2.5e-3, 0, 0, 0, 2.5e-3]
            bag.write("imu/data", imu, stamp)
            if k % 2 == 0:
                odom = Odometry()
                odom.header.stamp = stamp
                odom.header.frame_id = "odom"
                odom.child_frame_id = "base_link"
                odom.twist.twist.linear.x = v + rng.normal(0.0, 0.05)
                odom.twist.twist.angular.z = w + rng.normal(0.0, 0.005)
                cov = [0.0] * 36
                cov[0], cov[7], cov[14], cov[21], cov[28], cov[35] = 2.5e-3, 2.5e-3, 2.5e-3, 1e6, 1e6, 2.5e-5
                odom.twist.covariance = cov
                bag.write("wheel/odom", odom, stamp)
            if k % 10 == 0:
                c, s = math.cos(yaw), math.sin(yaw)
                east = x + c * GPS_LEVER_ARM[0] - s * GPS_LEVER_ARM[1] + rng.normal(0.0, GPS_SIGMA_M)
                north = y + s * GPS_LEVER_ARM[0] + c * GPS_LEVER_ARM[1] + rng.normal(0.0, GPS_SIGMA_M)
                up = GPS_LEVER_ARM[2] + rng.normal(0.0, GPS_SIGMA_M)
                fix = NavSatFix()
                fix.header.stamp = stamp
                fix.header.frame_id = "gps"
                fix.status.status = NavSatStatus.STATUS_FIX
                fix.latitude, fix.longitude, fix.altitude = enu_to_geodetic(east, north, up, *ORIGIN)
                fix.position_covariance = [GPS_SIGMA_M ** 2, 0, 0, 0, GPS_SIGMA_M ** 2, 0, 0, 0, GPS_SIGMA_M ** 2]
                fix.position_covariance_type = NavSatFix.COVARIANCE_TYPE_DIAGONAL_KNOWN
                bag.write("gps/fix", fix, stamp)
    x, y, _, _, _ = truth(duration_s)
    return x, y, 0.0
