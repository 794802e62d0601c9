"""The soak's analysis (dkff_localization.robustness.soak) on made-up samples: a flat run passes, and each of
growing memory, an excursion, a stall and a CPU creep is reported."""
from dkff_localization.robustness import soak


def drive(n=100, rss=27.0, rss_slope=0.0, cpu_ms=0.08, error_m=0.01, stddev_m=0.02):
    """n samples 5 s apart, 2000 measurements per interval."""
    return [{"wall_s": 5.0 * k, "ros_s": 1000.0 + 10.0 * k, "rss_mb": rss + rss_slope * k,
             "cpu_s": 2000 * k * cpu_ms / 1000.0, "processed": 2000 * k, "lag_s": 0.05, "error_m": error_m,
             "stddev_m": stddev_m, "non_finite": 0} for k in range(n)]


def failures(samples):
    return soak.check(soak.analyze(samples), max_growth_mb=20.0, max_error_m=1.5, max_outside_3_sigma=0.01,
                      max_rss_growth_fraction=0.05, max_cpu_p50_ratio=1.1)


def test_a_flat_run_passes():
    summary = soak.analyze(drive())
    assert failures(drive()) == []
    assert abs(summary["cpu_ms_p50_by_quarter"][0] - 0.08) < 1e-9
    assert summary["lag_s_max"] == 0.05


def test_growing_rss_fails_the_second_half_bound():
    # +0.1 MB per sample: 27 -> 37 MB, about +18 % over the second half, under the 20 MB bound.
    assert any("RSS grew by" in f for f in failures(drive(rss_slope=0.1)))


def test_an_excursion_and_a_stall_are_reported():
    samples = drive()
    samples[60] = dict(samples[60], error_m=2.25, stddev_m=0.8, lag_s=1.9)   # inside its 3 sigma, 2.25 m off
    summary = soak.analyze(samples)
    assert summary["samples_over_1_5_m"] == 1 and summary["outside_3_sigma_fraction"] == 0.0
    assert summary["lag_s_max"] == 1.9
    assert any("more than 1.50 m off" in f for f in failures(samples))


def test_cpu_creep_fails_the_median_bound():
    samples = drive()
    late = drive(cpu_ms=0.1)   # the last quarter's intervals at 0.1 ms instead of 0.08
    for k in range(75, 100):
        samples[k]["cpu_s"] = samples[74]["cpu_s"] + late[k]["cpu_s"] - late[74]["cpu_s"]
    assert any("CPU per measurement (p50)" in f for f in failures(samples))
