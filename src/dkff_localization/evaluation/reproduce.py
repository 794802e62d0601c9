"""scripts/reproduce_paper and `make evaluate`: the batch of docs/EVALUATION.md. Writes results.json and
results.md into --out and the figures into --images."""
import argparse
import json
import math
import os
import sys
import time

from dkff_localization.evaluation import experiment_report as rep
from dkff_localization.evaluation import paper_runs as pr
from dkff_localization.evaluation import metrics, recorder
from dkff_localization.evaluation.experiments import (ExperimentError, aggregate, copy_spec, make_scenario,
                                                      run_spec, truth_trajectory)
from dkff_localization.sim.params import deep_merge

PARTS = ("tables", "variance", "fig13", "hills", "centralized")


def parse(argv):
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--seeds", type=int, default=5, help="seeds per experiment (Fig. 13 and beyond: min(3, seeds))")
    p.add_argument("--duration", type=float, default=60.0, help="[s] simulated drive per run")
    p.add_argument("--only", nargs="*", choices=PARTS, default=list(PARTS), help="experiments to run")
    p.add_argument("--map", choices=("demo", "real"), default="demo",
                   help="demo: the package's town (default); real: ../shared/data Karlsruhe map")
    p.add_argument("--out", default=os.path.join(os.getcwd(), "evaluation_output"), help="results and bags")
    p.add_argument("--images", default=None, help="directory of the PNG figures (default: --out)")
    p.add_argument("--no-bound", action="store_true", help="skip the PCRLB")
    return p.parse_args(argv)


def main(argv=None):
    a = parse(argv)
    images = a.images or a.out
    os.makedirs(a.out, exist_ok=True)
    os.makedirs(images, exist_ok=True)
    work = os.path.join(a.out, "work")
    seeds = list(range(1, a.seeds + 1))
    few = seeds[:3]
    results, md = {}, []
    t_start = time.monotonic()

    def spec_on_map(spec):
        if a.map == "real":
            if not os.path.exists(pr.REAL_MAP):
                raise ExperimentError("the real map %s is absent" % pr.REAL_MAP)
            return copy_spec(spec, sim=pr.real_map_sim(spec.sim), name=spec.name + "_real")
        return spec

    def run(spec, use_seeds):
        r = run_spec(spec_on_map(spec), use_seeds, work, with_bound=not a.no_bound)
        return [(name, aggregate(v)) for name, v in r.items()]

    try:
        if "tables" in a.only:
            rows = run(pr.tables_spec(a.duration), seeds)
            results["tables"] = dict(rows)
            by = dict(rows)
            md += ["## Table 2 (%d seeds x %.0f s)" % (len(seeds), a.duration),
                   rep.accuracy_table([(n, by[n]) for n in pr.PAPER_TABLE2], pr.PAPER_TABLE2), "",
                   "## Table 3 (%d seeds x %.0f s)" % (len(seeds), a.duration),
                   rep.accuracy_table([(n, by[n]) for n in pr.PAPER_TABLE3], pr.PAPER_TABLE3), ""]
            rep.plot_bars(os.path.join(images, "tables.png"), rows, "Tables 2 and 3: one feature of each kind")
        if "variance" in a.only:
            # The other reading of the paper: the quoted figures as variances (sigma = sqrt).
            spec = pr.tables_spec(a.duration)
            spec = copy_spec(spec, name="tables_variance", sim=deep_merge(spec.sim, {"sensors": {
                "lidar": {"sigma_m": [math.sqrt(10.0)] * 3},
                "camera": {"points": {"sigma_px": math.sqrt(10.0)}, "lines": {"sigma_rho_px": math.sqrt(5.0)}}}}))
            rows = run(spec, seeds)
            results["tables_variance"] = dict(rows)
            md += ["## Tables 2 and 3, noise figures read as variances (%d seeds)" % len(seeds),
                   rep.accuracy_table(rows, {**pr.PAPER_TABLE2, **pr.PAPER_TABLE3}), ""]
        if "fig13" in a.only:
            counts = (1, 2, 3, 4, 6)
            by_sigma = {}
            for sigma in (5.0, 20.0, 50.0):
                by_sigma[sigma] = dict(run(pr.fig13_spec(sigma, counts, a.duration), few))
            results["fig13"] = {str(k): v for k, v in by_sigma.items()}
            rep.plot_fig13(os.path.join(images, "fig13_camera_points.png"), by_sigma, counts)
            md += ["## Fig. 13 (%d seeds): lateral / longitudinal RMSE [m] (PCRLB)" % len(few),
                   "| pixel sigma | " + " | ".join("N = %d" % n for n in counts) + " |",
                   "|---|" + "---|" * len(counts)]
            for sigma, aggs in sorted(by_sigma.items()):
                md.append("| %g px | " % sigma + " | ".join(
                    "%.3f / %.3f (%s / %s)" % (aggs["n%d" % n]["lateral_rmse_m"], aggs["n%d" % n]["longitudinal_rmse_m"],
                                               rep._f(aggs["n%d" % n].get("bound_lateral_m")),
                                               rep._f(aggs["n%d" % n].get("bound_longitudinal_m")))
                    for n in counts) + " |")
            md.append("")
        if "hills" in a.only:
            rows = run(pr.hills_spec(a.duration), few)
            results["hills"] = dict(rows)
            md += ["## Filter 2D vs Filter 3D on hills (%d seeds)" % len(few), rep.extended_table(rows), ""]
            spec = spec_on_map(pr.hills_spec(a.duration))
            truth = truth_trajectory(make_scenario(spec.sim, few[0]))
            series = [(rep.LABELS[n], metrics.evaluate_trajectories(recorder.read_csv(os.path.join(
                work, "%s_%s_seed%d.csv" % (spec.name, n, few[0]))), truth)) for n in ("filter2d", "filter3d")]
            rep.plot_error_over_time(os.path.join(images, "hills_2d_vs_3d.png"), series,
                                     "Hills, seed %d: Filter 2D against Filter 3D" % few[0])
        if "centralized" in a.only:
            try:
                rows = run(pr.centralized_spec(a.duration), few)
                results["centralized"] = dict(rows)
                md += ["## DKFF vs centralized EKF (%d seeds)" % len(few), rep.extended_table(rows), ""]
            except ExperimentError as e:
                print("reproduce_paper: centralized EKF comparison skipped: %s" % e, file=sys.stderr)
                md += ["## DKFF vs centralized EKF", "not run: %s" % e, ""]
    except ExperimentError as e:
        print("reproduce_paper: %s" % e, file=sys.stderr)
        return 1
    md.append("Batch time: %.0f s wall." % (time.monotonic() - t_start))
    with open(os.path.join(a.out, "results.json"), "w") as f:
        json.dump(results, f, indent=1, default=float)
    with open(os.path.join(a.out, "results.md"), "w") as f:
        f.write("\n".join(md) + "\n")
    print("\n".join(md))
    return 0
