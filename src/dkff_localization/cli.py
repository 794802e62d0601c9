"""Command-line helpers shared by the package's rospy nodes."""
import os
import sys


def exit_on_help(doc, argv=None):
    """Prints the node's usage (its docstring) and exits 0 when the arguments ask for --help / -h: before
    rospy.init_node, which would wait for a ROS master."""
    args = sys.argv if argv is None else argv
    if any(a in ("-h", "--help") for a in args[1:]):
        name = os.path.basename(args[0])
        print("usage: rosrun dkff_localization %s [__name:=NAME] [_param:=value] [topic:=remapped]\n\n%s"
              % (name, (doc or "").strip()))
        sys.exit(0)
