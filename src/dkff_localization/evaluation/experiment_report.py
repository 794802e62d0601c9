"""Markdown tables and matplotlib figures of the batch experiments (scripts/reproduce_paper)."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after the backend choice)

LABELS = {"point3d_sensor": "one 3D point, 3D sensor", "line_camera": "one 3D line, camera",
          "point3d_and_line": "both (point by 3D sensor + line)", "point_camera": "one 3D point, camera",
          "point_camera_and_line": "both (point + line, camera)", "filter2d": "Filter 2D", "filter3d": "Filter 3D",
          "dkff": "DKFF (one local filter per input)", "centralized_ekf": "centralized EKF (one local filter)"}


def _f(v, digits=3):
    return "-" if v is None or v != v else ("%.*f" % (digits, v))


def accuracy_table(rows, paper=None):
    """rows: [(name, aggregate dict)]; paper: {name: (lat, long)}. Markdown with the paper's figure, the mean
    absolute error (the paper's "average error"), the RMSE, the PCRLB and RMSE / sqrt(PCRLB), lat/long."""
    head = ("| feature | paper lat/long [m] | mean abs lat/long [m] | RMSE lat/long [m] | PCRLB lat/long [m] | "
            "RMSE/PCRLB lat/long | NEES (dof 3, ideal 3) |")
    lines = [head, "|" + "---|" * 7]
    for name, a in rows:
        p = (paper or {}).get(name)
        lines.append("| %s | %s | %s / %s | %s / %s | %s / %s | %s / %s | %s |" % (
            LABELS.get(name, name), "%g / %g" % p if p else "-",
            _f(a["lateral_mean_abs_m"]), _f(a["longitudinal_mean_abs_m"]),
            _f(a["lateral_rmse_m"]), _f(a["longitudinal_rmse_m"]),
            _f(a.get("bound_lateral_m")), _f(a.get("bound_longitudinal_m")),
            _f(a.get("ratio_lateral"), 2), _f(a.get("ratio_longitudinal"), 2), _f(a["nees_mean"], 2)))
    return "\n".join(lines)


def extended_table(rows):
    """Vertical and heading error, NEES and the localizer's CPU per run (Filter 2D/3D, DKFF/EKF)."""
    lines = ["| run | RMSE lat/long [m] | RMSE vertical [m] | RMSE heading [deg] | PCRLB lat/long [m] | NEES mean | "
             "localizer CPU per run [s] |", "|" + "---|" * 7]
    for name, a in rows:
        lines.append("| %s | %s / %s | %s | %s | %s / %s | %s | %s |" % (
            LABELS.get(name, name), _f(a["lateral_rmse_m"]), _f(a["longitudinal_rmse_m"]), _f(a["vertical_rmse_m"]),
            _f(a["heading_rmse_rad"] * 57.29577951308232, 2), _f(a.get("bound_lateral_m")),
            _f(a.get("bound_longitudinal_m")), _f(a["nees_mean"], 2), _f(a["cpu_s"], 3)))
    return "\n".join(lines)


def plot_fig13(path, by_sigma, counts):
    """Lateral (A) and longitudinal (B) RMSE against the number of camera points per frame, one curve per
    pixel-noise level, with the PCRLB dashed: like the paper's Fig. 13."""
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for (sigma, aggs), colour in zip(sorted(by_sigma.items()), plt.rcParams["axes.prop_cycle"].by_key()["color"]):
        for ax, key in zip(axes, ("lateral", "longitudinal")):
            ax.plot(counts, [aggs["n%d" % n]["%s_rmse_m" % key] for n in counts], "o-", color=colour,
                    label="sigma %g px" % sigma)
            bounds = [aggs["n%d" % n].get("bound_%s_m" % key) for n in counts]
            if all(b is not None for b in bounds):
                ax.plot(counts, bounds, "--", color=colour, alpha=0.7)
    for ax, title in zip(axes, ("A: lateral", "B: longitudinal")):
        ax.set_title("%s position error (dashed: PCRLB)" % title)
        ax.set_xlabel("3D points seen by the camera per frame")
        ax.set_ylabel("RMSE [m]")
        ax.set_yscale("log")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend()
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def plot_bars(path, rows, title):
    """Lateral and longitudinal RMSE per run with the PCRLB as a marker."""
    fig, ax = plt.subplots(figsize=(9, 4))
    names = [n for n, _ in rows]
    x = range(len(rows))
    lat = [a["lateral_rmse_m"] for _, a in rows]
    lon = [a["longitudinal_rmse_m"] for _, a in rows]
    ax.bar([i - 0.2 for i in x], lat, 0.4, label="lateral RMSE")
    ax.bar([i + 0.2 for i in x], lon, 0.4, label="longitudinal RMSE")
    for i, (_, a) in enumerate(rows):
        if a.get("bound_lateral_m") is not None:
            ax.plot([i - 0.2, i + 0.2], [a["bound_lateral_m"], a["bound_longitudinal_m"]], "k_", markersize=18,
                    label="PCRLB" if i == 0 else None)
    ax.set_xticks(list(x))
    ax.set_xticklabels([LABELS.get(n, n) for n in names], rotation=15, ha="right", fontsize=8)
    ax.set_yscale("log")
    ax.set_ylabel("[m]")
    ax.set_title(title)
    ax.legend()
    ax.grid(True, axis="y", which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def plot_error_over_time(path, series, title):
    """Horizontal position error against time for several runs; series: [(label, ErrorSeries)]."""
    import numpy as np
    fig, ax = plt.subplots(figsize=(9, 3.5))
    for label, e in series:
        t = e.stamps_s - e.stamps_s[0]
        ax.plot(t, np.maximum(np.hypot(e.lateral_m, e.longitudinal_m), 1e-4), label=label)
    ax.set_yscale("log")
    ax.set_xlabel("time since the start [s]")
    ax.set_ylabel("horizontal error [m]")
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
