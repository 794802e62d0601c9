"""ROS node `camera_renderer`: camera images of the simulated drive, for the camera path from pixels.

It rebuilds the simulator's scenario from the same parameters (config/simulator.yaml, the simulator's
`config_file` and private parameters under `~simulator_namespace`, default /simulator), so its trajectory is
the simulator's, and renders one image per CameraInfo the simulator publishes (`camera/camera_info`), at that
stamp's true pose. Publishes `camera/render/image_raw` (mono8) and `camera/render/camera_info` (its own: the
rendered size, and the lens distortion when `~distortion` is set) with the same header.

Private parameters: `~width`, `~height` [px] (default: the simulator camera's; K is scaled), `~distortion`
(plumb_bob k1 k2 p1 p2 k3; [] = none), `~seed` (default: the simulator's), `~shadows`, `~vehicles` (true).
"""
import os
import sys

import numpy as np
import rospy
import yaml
from sensor_msgs.msg import CameraInfo, Image

from .params import deep_merge


def _simulator_config(pkg):
    with open(os.path.join(pkg, "config", "simulator.yaml")) as f:
        config = yaml.safe_load(f) or {}
    private = rospy.get_param(rospy.get_param("~simulator_namespace", "/simulator"), {})
    config_file = private.pop("config_file", "")
    if config_file:
        with open(config_file) as f:
            config = deep_merge(config, yaml.safe_load(f) or {})
    return deep_merge(config, private)


class RendererNode:
    def __init__(self, scenario):
        from .render import CameraRenderer
        self.scenario = scenario
        cam = scenario.sensor("camera")
        self.camera = cam
        width = int(rospy.get_param("~width", cam.camera.width))
        height = int(rospy.get_param("~height", cam.camera.height))
        if width < 16 or height < 16:
            raise ValueError("~width and ~height must be >= 16 px")
        self.K = cam.camera.K.copy()
        self.K[0] *= width / cam.camera.width
        self.K[1] *= height / cam.camera.height
        D = [float(x) for x in rospy.get_param("~distortion", [])]
        if D and len(D) != 5:
            raise ValueError("~distortion: plumb_bob needs 5 coefficients k1 k2 p1 p2 k3")
        self.D = D
        self.renderer = CameraRenderer(scenario.hd_map, width, height, self.K, D=D or None,
                                       seed=int(rospy.get_param("~seed", scenario.seed)),
                                       shadows=bool(rospy.get_param("~shadows", True)),
                                       vehicles=bool(rospy.get_param("~vehicles", True)))
        self.size = (width, height)
        self.image_pub = rospy.Publisher("camera/render/image_raw", Image, queue_size=2)
        self.info_pub = rospy.Publisher("camera/render/camera_info", CameraInfo, queue_size=2)
        self.frames = 0
        rospy.Subscriber("camera/camera_info", CameraInfo, self.on_info, queue_size=1, buff_size=1 << 20)

    def info(self, header):
        m = CameraInfo(header=header, width=self.size[0], height=self.size[1])
        m.distortion_model = "plumb_bob"
        m.D = list(self.D) if self.D else [0.0] * 5
        m.K = [float(x) for x in self.K.ravel()]
        m.R = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
        P = np.zeros((3, 4))
        P[:, :3] = self.K
        m.P = [float(x) for x in P.ravel()]
        return m

    def on_info(self, msg):
        from .sensors import base_pose
        t = msg.header.stamp.to_sec() - self.scenario.start_time_s
        state = self.scenario.trajectory.state(max(t, 0.0))
        img, _ = self.renderer.render(self.camera.pose(state), base_pose(state), t, int(round(t * 1000)))
        out = Image(header=msg.header, height=img.shape[0], width=img.shape[1], encoding="mono8", is_bigendian=0,
                    step=img.shape[1], data=img.tobytes())
        self.info_pub.publish(self.info(msg.header))
        self.image_pub.publish(out)
        self.frames += 1


def main():
    if "--help" in sys.argv[1:] or "-h" in sys.argv[1:]:  # before init_node, which waits for a master
        print("usage: rosrun dkff_localization camera_renderer [_config_file:=sim.yaml] [_seed:=N] ...\n"
              "Renders the simulated drive's camera images (sensor_msgs/Image) from the simulator's\n"
              "configuration and CameraInfo (docs/SIMULATOR.md).")
        return
    rospy.init_node("camera_renderer")
    try:
        from .node import package_dir
        from .scenario import Scenario
        pkg = package_dir()
        node = RendererNode(Scenario(_simulator_config(pkg), package_dir=pkg))
    except Exception as e:  # configuration, map and route problems: one clear line
        rospy.logfatal("camera_renderer: %s", e)
        sys.exit(1)
    rospy.loginfo("camera_renderer: %dx%d images%s", node.size[0], node.size[1],
                  " with lens distortion" if node.D else "")
    rospy.spin()
