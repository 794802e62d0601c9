"""launch/localization.launch as a vehicle's launch file includes it: /use_sim_time only when given, required
and respawn as arguments, the ns argument (roslaunch's own loader, no master)."""
import os

import pytest

roslaunch = pytest.importorskip("roslaunch")
REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.realpath(__file__))))
LAUNCH = os.path.join(REPO, "launch", "localization.launch")


def load(*args, path=LAUNCH):
    try:
        import rospkg
        rospkg.RosPack().get_path("dkff_localization")
    except Exception:
        pytest.skip("dkff_localization is not on ROS_PACKAGE_PATH (source the workspace)")
    config = roslaunch.config.load_config_default([(path, list(args))], None, verbose=False)
    return config, {n.namespace + n.name: n for n in config.nodes}


def test_defaults_leave_use_sim_time_alone_and_nothing_required():
    config, nodes = load()
    assert "/use_sim_time" not in config.params
    assert set(nodes) == {"/dkff_localization"}
    node = nodes["/dkff_localization"]
    assert not node.required and not node.respawn
    assert "/dkff_localization/frequency" in config.params


@pytest.mark.parametrize("value", ["true", "false"])
def test_use_sim_time_set_when_given(value):
    config, _ = load("use_sim_time:=" + value)
    assert config.params["/use_sim_time"].value is (value == "true")


def test_required_respawn_and_namespace():
    _, nodes = load("required:=true", "ns:=car1", "node_name:=loc")
    assert set(nodes) == {"/car1/loc"} and nodes["/car1/loc"].required
    config, nodes = load("respawn:=true", "respawn_delay:=2.5", "use_nodelet:=true", "ns:=a/b")
    assert set(nodes) == {"/a/b/dkff_localization_manager", "/a/b/dkff_localization"}
    assert all(n.respawn and n.respawn_delay == 2.5 and not n.required for n in nodes.values())
    assert "/a/b/dkff_localization/inputs" in config.params


def test_included_inside_a_vehicle_namespace_keeps_its_sim_time(tmp_path):
    vehicle = tmp_path / "vehicle.launch"
    vehicle.write_text('<launch><param name="/use_sim_time" value="true"/><group ns="vehicle">'
                       '<include file="%s"/></group></launch>' % LAUNCH)
    config, nodes = load(path=str(vehicle))
    assert config.params["/use_sim_time"].value is True
    assert set(nodes) == {"/vehicle/dkff_localization"}
