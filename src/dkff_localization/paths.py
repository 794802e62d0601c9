"""Where the package's files are: its share directory (maps, config, launch) through rospkg, so that the tools run
the same from a devel space, an install space or a source checkout, and the real data next to the repository."""
import os

PACKAGE = "dkff_localization"


def package_dir():
    """The package directory: rospkg's (devel: the source package, install: share/dkff_localization); without
    ROS_PACKAGE_PATH the source tree this module lives in."""
    try:
        import rospkg
        return rospkg.RosPack().get_path(PACKAGE)
    except Exception:  # rospkg missing or the package not on ROS_PACKAGE_PATH
        return os.path.dirname(os.path.dirname(os.path.dirname(os.path.realpath(__file__))))


def source_root():
    """The directory that really holds package.xml: the repository for a devel space (whose source entry may be
    a folder of links to it), the share directory for an install space."""
    return os.path.dirname(os.path.realpath(os.path.join(package_dir(), "package.xml")))


def shared_data_dir():
    """The real data (Lanelet2 map, Jackal bag) in ../shared/data next to the repository; absent in an install."""
    return os.path.normpath(os.path.join(source_root(), "..", "shared", "data"))
