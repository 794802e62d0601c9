"""Set (a) of the realistic evaluation against the GPS's own slow error (docs/EVALUATION.md, "Real roads"):
one drive simulated and replayed with GPS + odometry + IMU (+ steering), its horizontal error plotted with the
simulator's true Gauss-Markov error of the fixes. Without map features that error is not separable from the
position: the estimate follows it.

  evaluate_real_roads --gps-error-figure docs/images/real_roads_gps_error.png [--gps-error-drive real01:3]
"""
import os

import numpy as np

from dkff_localization.evaluation import experiments as ex
from dkff_localization.evaluation import real_roads as rr
from dkff_localization.evaluation import real_roads_score as rs
from dkff_localization.evaluation.sim_bag import write_bag
from dkff_localization.evaluation.trajectory import align


def run(drive_name, seed, work_dir, profile="car", calibration=None):
    """(t [s], estimate error east/north (N, 2), true Gauss-Markov error east/north (N, 2)) after SKIP_S."""
    n = int(drive_name[4:]) if drive_name.startswith("real") else 0
    drive = next(d for d in rr.drives(n, with_demo=drive_name == "demo_town") if d.name == drive_name)
    scenario = rr.make_scenario(drive, seed)
    os.makedirs(work_dir, exist_ok=True)
    bag = os.path.join(work_dir, "%s_seed%d.bag" % (drive_name, seed))
    markov = []
    write_bag(scenario, bag, on_measurement=lambda m: markov.append((m.describes_s, m.data["markov_error"][:2]))
              if m.sensor == "gps" else None)
    cfg = rr.localizer_config(profile, "a", scenario, calibration)
    name = "%s_seed%d_%s_a_gps" % (drive_name, seed, profile)
    out_bag = os.path.join(work_dir, name + "_out.bag")
    estimate, _, _ = rs.replay(bag, cfg, work_dir, name, out_bag)
    a = align(estimate, ex.truth_trajectory(scenario))
    t = a.stamps_s - scenario.start_time_s
    keep = t >= rs.SKIP_S
    tm = np.array([m[0] for m in markov])
    gm = np.array([m[1] for m in markov])
    gm_at = np.column_stack([np.interp(t[keep], tm, gm[:, k]) for k in range(2)])
    for f in (bag, out_bag):
        os.remove(f)
    return t[keep], (a.estimate_position_m - a.truth_position_m)[keep, :2], gm_at


def figure(path, drive_name="real01", seed=3, work_dir=".build/real_roads_gps", calibration=None):
    """Writes the figure; returns its numbers (RMSEs of the error, of the GPS's slow error, of their gap)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    t, err, gm = run(drive_name, seed, work_dir, calibration=calibration)

    def rmse(x):
        return float(np.sqrt(np.mean(np.sum(x * x, axis=1))))
    numbers = {"drive": drive_name, "seed": seed, "set_a_rmse_m": rmse(err), "gps_markov_rmse_m": rmse(gm),
               "gap_rmse_m": rmse(err - gm),
               "correlation_east": float(np.corrcoef(err[:, 0], gm[:, 0])[0, 1]),
               "correlation_north": float(np.corrcoef(err[:, 1], gm[:, 1])[0, 1])}
    fig, axes = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
    for k, (ax, axis) in enumerate(zip(axes, ("east", "north"))):
        ax.plot(t, err[:, k], label="set (a) estimate error")
        ax.plot(t, gm[:, k], "--", label="GPS Gauss-Markov error (truth)")
        ax.set_ylabel("%s [m]" % axis)
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="best", fontsize=8)
    axes[0].set_title("%s seed %d, set (a): RMSE %.2f m, GPS slow error %.2f m, gap %.2f m"
                      % (drive_name, seed, numbers["set_a_rmse_m"], numbers["gps_markov_rmse_m"],
                         numbers["gap_rmse_m"]), fontsize=9)
    axes[1].set_xlabel("time [s]")
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return numbers
