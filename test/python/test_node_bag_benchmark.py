"""scripts/benchmark_node --bag's table (node_bag_benchmark.report): each rate against the first one, during the
play at the same stamps (interpolated) and after it at identical stamps; rosbag play's /clock count."""
from dkff_localization import node_bag_benchmark


def result(rate, trajectory, after, clocks):
    return {"rate": rate, "messages": 100, "cpu_per_message_s": 1e-4, "idle_fraction": 0.01,
            "marginal_per_message_s": 5e-5, "filters": {"odom": {"used": 90, "rejected_gate": 0,
                                                                  "rejected_invalid": 1, "dropped_late": 2,
                                                                  "dropped_queue": 3}},
            "final": trajectory[-1] if trajectory else None, "trajectory": trajectory, "after_play": after,
            "play_clocks": len(clocks), "last_play_clock_s": max(clocks) if clocks else None,
            "load_average": (1.0, 1.0, 1.0), "clock_hz": 100.0, "play_queue": 10000}


def rows(results):
    return [line.split(" | ") for line in node_bag_benchmark.report(results).splitlines()[2:len(results) + 2]]


def test_after_the_play_compares_identical_stamps_and_shows_a_difference():
    reference = result(1, [(1.0, 0.0, 0.0, 0.0), (2.0, 1.0, 0.0, 0.0)], [(3.0, 2.0, 0.0, 0.0), (3.1, 2.1, 0.0, 0.0)],
                       [1.0, 2.0])
    fast = result(200, [], [(3.1, 2.1, 0.0, 0.5), (3.2, 9.0, 9.0, 9.0)], [])
    ref_row, fast_row = rows([reference, fast])
    assert fast_row[-2] == "0.500 (1 stamps)"     # only 3.1 s is in both runs
    assert fast_row[-3] == "0; -"                  # no output during the play
    assert fast_row[-1].startswith("0 (-)")        # no /clock during the play
    assert ref_row[-2] == "0.000 (2 stamps)" and ref_row[-1].startswith("2 (2.00)")
    assert fast_row[5] == "3 / 2 / 1"              # dropped_queue / dropped_late / rejected_invalid


def test_during_the_play_the_largest_difference_at_interpolated_stamps():
    reference = result(1, [(1.0, 0.0, 0.0, 0.0), (2.0, 2.0, 0.0, 0.0)], [], [1.0])
    fast = result(20, [(1.5, 1.0, 0.0, 0.0), (1.75, 1.5, 0.4, 0.0)], [], [1.0])
    assert rows([reference, fast])[1][-3] == "2; 0.400"
