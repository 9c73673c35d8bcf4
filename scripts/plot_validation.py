#!/usr/bin/python3
"""Plots of holdfast-validate (docs/validation.md), after the thesis's Figures 4.4-4.25.

usage: plot_validation.py OUT_DIR
Reads OUT_DIR/summary.csv and OUT_DIR/<run>.csv; writes OUT_DIR/<run>.png (position and
orientation panels, with the bounds of OUT_DIR/constraints.csv dotted on them for constrained
controllers), OUT_DIR/input_usage_{pitch,surge}.png (Figs 4.14 and 4.25) and
OUT_DIR/peak_vs_certainty.png; for the arm scenario (docs/vehicles.md) also
OUT_DIR/input_usage_arm_bluerov2.png (vertical thrusters, pitch and roll) and
OUT_DIR/arm_wrench.png (the Reach Alpha 5's wrench on the BlueROV2). Needs Debian's
python3-matplotlib (run with /usr/bin/python3).
"""
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return rows


def column(rows, name, scale=1.0):
    return [float(r[name]) * scale for r in rows]


ARM_SCENARIOS = ("arm_bluerov2",)
SCENARIO_TITLES = {
    "arm_bluerov2": "BlueROV2 Heavy with the Reach Alpha 5 task",
    "pitch_envelope": "28 N m pitch moment (beyond capacity)",
    "depth_ceiling": "recovery under a depth ceiling, 28 N m pitch moment",
    "arm_envelope": "BlueROV2 Heavy recovery during the arm task",
}
# Scenario names with an underscore, so that the run id splits after them.
COMPOUND_SCENARIOS = ARM_SCENARIOS + ("pitch_envelope", "depth_ceiling", "arm_envelope")


def title_of(run_id):
    """'pitch_mpc_offset_free_c050_rate25_lag0.1' -> 'pitch disturbance, offset-free MPC (c=50%), rate limit 25 N, lag 0.1 s'."""
    scenario = next((a for a in COMPOUND_SCENARIOS if run_id.startswith(a + "_")), None)
    if scenario is not None:
        rest = run_id[len(scenario) + 1:]
    else:
        scenario, rest = run_id.split("_", 1)
    extras = []
    parts = rest.split("_")
    while parts and (parts[-1].startswith("rate") or parts[-1].startswith("lag")):
        tail = parts.pop()
        extras.insert(0, f"rate limit {tail[4:]} N" if tail.startswith("rate") else f"lag {tail[3:]} s")
    certainty = None
    if parts and parts[-1].startswith("c") and parts[-1][1:].isdigit():
        certainty = int(parts.pop()[1:])
    names = {"mpc": "MPC", "mpc_offset_free": "offset-free MPC", "pilim": "PILIM", "open_loop": "open loop",
             "mpc_pitch_envelope": "MPC with the soft pitch envelope", "mpc_depth_ceiling": "MPC with the hard depth ceiling",
             "mpc_arm_envelope": "MPC with the soft attitude envelope"}
    label = names.get("_".join(parts), "_".join(parts).replace("_", " "))
    if certainty is not None:
        label += f" (c={certainty}%)"
    return ", ".join([SCENARIO_TITLES.get(scenario, f"{scenario} disturbance"), label] + extras)


POSITION_STATES = ("x", "y", "z")
ANGLE_STATES = ("phi", "theta", "psi")
STATE_LABELS = {"x": "x", "y": "y", "z": "z", "phi": "φ", "theta": "θ", "psi": "ψ"}


def read_constraints(out):
    """OUT_DIR/constraints.csv (holdfast-validate, constrained controllers' runs), by run."""
    path = os.path.join(out, "constraints.csv")
    by_run = {}
    if os.path.exists(path):
        for r in read_csv(path):
            by_run.setdefault(r["run"], []).append(r)
    return by_run


def draw_constraints(ax_position, ax_angle, rows, t, constraints):
    """The bounds of constraints on the plotted states: a single state's as dashed lines on its
    panel; a combination of states of one panel as its dashed curve with its bounds. Rows with
    inputs (thrust budgets) are not drawn here."""
    deg = 180.0 / math.pi
    for c in constraints:
        if c["inputs"] == "1" or not c["states"]:
            continue
        terms = [(name, float(value)) for name, value in (term.split(":") for term in c["states"].split(";"))]
        names = [name for name, _ in terms]
        if all(n in ANGLE_STATES for n in names):
            ax, scale = ax_angle, deg
        elif all(n in POSITION_STATES for n in names):
            ax, scale = ax_position, 1.0
        else:
            continue
        kind = "soft" if c["soft"] == "1" else "hard"
        if len(terms) == 1 and terms[0][1] == 1.0:
            label = f"{c['constraint']} ({kind})"
            color = "k"
        else:
            expression = " ".join(f"{'+' if v >= 0 else '-'} {'' if abs(v) == 1 else f'{abs(v):g} '}{STATE_LABELS[n]}"
                                  for n, v in terms).lstrip("+ ")
            values = [sum(v * float(r[n]) for n, v in terms) * scale for r in rows]
            line, = ax.plot(t, values, linestyle="--", linewidth=1.0, label=f"{expression}")
            color = line.get_color()
            label = f"{c['constraint']} ({kind})"
        for bound in (c["lower"], c["upper"]):
            value = float(bound)
            if math.isfinite(value):
                ax.axhline(value * scale, color=color, linestyle=":", linewidth=1.2, label=label)
                label = None


def plot_run(out, run_id, constraints=()):
    rows = read_csv(os.path.join(out, run_id + ".csv"))
    t = column(rows, "time_s")
    deg = 180.0 / math.pi
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 3.8))
    for name, label in (("x", "x"), ("y", "y"), ("z", "z (depth)")):
        ax1.plot(t, column(rows, name), label=label)
    ax1.set_xlabel("time [s]")
    ax1.set_ylabel("position [m]")
    ax1.grid(True, alpha=0.3)
    for name, label in (("phi", "φ"), ("theta", "θ"), ("psi", "ψ")):
        ax2.plot(t, column(rows, name, deg), label=label)
    draw_constraints(ax1, ax2, rows, t, constraints)
    ax1.legend(loc="best")
    ax2.set_xlabel("time [s]")
    ax2.set_ylabel("orientation [deg]")
    ax2.grid(True, alpha=0.3)
    ax2.legend(loc="best")
    fig.suptitle(title_of(run_id))
    fig.tight_layout()
    fig.savefig(os.path.join(out, run_id + ".png"), dpi=110)
    plt.close(fig)


def plot_input_usage(out, scenario, mpc_id, pilim_id):
    """Fig 4.14 (pitch: heave thrusters and θ) / Fig 4.25 (surge: surge thrusters and x)."""
    pitch = scenario == "pitch"
    thrusters = ("F5", "F6") if pitch else ("F1", "F2")
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8))
    for ax, run_id in zip(axes, (mpc_id, pilim_id)):
        path = os.path.join(out, run_id + ".csv")
        if not os.path.exists(path):
            continue
        rows = [r for r in read_csv(path) if float(r["time_s"]) <= 25.0]
        t = column(rows, "time_s")
        if pitch:
            ax.plot(t, column(rows, "theta", 180.0 / math.pi), color="black", label="θ")
            ax.set_ylabel("orientation [deg]")
        else:
            ax.plot(t, column(rows, "x"), color="black", label="x")
            ax.set_ylabel("position [m]")
        ax.set_xlabel("time [s]")
        ax.grid(True, alpha=0.3)
        twin = ax.twinx()
        for name in thrusters:
            twin.step(t, column(rows, name), where="post", label=name)
        twin.set_ylabel(f"thruster force ({'heave' if pitch else 'surge'}) [N]")
        lines = ax.get_legend_handles_labels()
        lines2 = twin.get_legend_handles_labels()
        ax.legend(lines[0] + lines2[0], lines[1] + lines2[1], loc="best")
        ax.set_title(title_of(run_id))
    fig.tight_layout()
    fig.savefig(os.path.join(out, f"input_usage_{scenario}.png"), dpi=110)
    plt.close(fig)


def plot_arm_input_usage(out, scenario, mpc_id, pilim_id):
    """Pitch, roll and the four vertical thrusters (T5-T8) during the arm task, MPC and PILIM."""
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8))
    for ax, run_id in zip(axes, (mpc_id, pilim_id)):
        path = os.path.join(out, run_id + ".csv")
        if not os.path.exists(path):
            continue
        rows = read_csv(path)
        t = column(rows, "time_s")
        ax.plot(t, column(rows, "theta", 180.0 / math.pi), color="black", label="θ")
        ax.plot(t, column(rows, "phi", 180.0 / math.pi), color="gray", label="φ")
        ax.set_ylabel("orientation [deg]")
        ax.set_xlabel("time [s]")
        ax.grid(True, alpha=0.3)
        twin = ax.twinx()
        for name in ("T5", "T6", "T7", "T8"):
            twin.step(t, column(rows, name), where="post", label=name)
        twin.set_ylabel("vertical thruster force [N]")
        lines = ax.get_legend_handles_labels()
        lines2 = twin.get_legend_handles_labels()
        ax.legend(lines[0] + lines2[0], lines[1] + lines2[1], loc="best", fontsize="small")
        ax.set_title(title_of(run_id), fontsize="medium")
    fig.tight_layout()
    fig.savefig(os.path.join(out, f"input_usage_{scenario}.png"), dpi=110)
    plt.close(fig)


def plot_arm_wrench(out, run_id):
    """The arm's wrench on the vehicle: the disturbance columns w1..w6 of an arm run."""
    path = os.path.join(out, run_id + ".csv")
    if not os.path.exists(path):
        return
    rows = read_csv(path)
    t = column(rows, "time_s")
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 3.8))
    for name, label in (("w1", "X (surge)"), ("w2", "Y (sway)"), ("w3", "Z (heave)")):
        ax1.plot(t, column(rows, name), label=label)
    ax1.set_ylabel("force on the vehicle [N]")
    for name, label in (("w4", "K (roll)"), ("w5", "M (pitch)"), ("w6", "N (yaw)")):
        ax2.plot(t, column(rows, name), label=label)
    ax2.set_ylabel("moment on the vehicle [N m]")
    for ax in (ax1, ax2):
        ax.set_xlabel("time [s]")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best")
    fig.suptitle("Reach Alpha 5 on the BlueROV2 Heavy: stow, reach forward, grasp, stow (RNEA, body frame)")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "arm_wrench.png"), dpi=110)
    plt.close(fig)


def plot_peaks(out, summary):
    scenarios = list(dict.fromkeys(r["scenario"] for r in summary))  # every scenario, in run order
    if not scenarios:
        return
    fig, axes = plt.subplots(1, len(scenarios), figsize=(5.5 * len(scenarios), 3.8), squeeze=False)
    for ax, scenario in zip(axes[0], scenarios):
        key, unit = ("peak_abs_x_m", "peak |x| [m]") if scenario == "surge" else ("peak_abs_theta_deg", "peak |θ| [deg]")
        rows = [r for r in summary if r["scenario"] == scenario]
        generated = list(dict.fromkeys(r["controller"] for r in rows if r["certainty"] != ""))
        for controller, marker in zip(generated, ("o-", "s-", "^-", "v-", "d-", "x-")):
            pts = sorted((float(r["certainty"]) * 100, float(r[key])) for r in rows
                         if r["controller"] == controller and r["certainty"] != ""
                         and r.get("rate_limit_N", "") in ("", "0") and r.get("thruster_lag_s", "") in ("", "0"))
            if pts:
                labels = {"mpc": "MPC", "mpc_offset_free": "offset-free MPC"}
                ax.plot([p[0] for p in pts], [p[1] for p in pts], marker, label=labels.get(controller, controller))
        pilim = [float(r[key]) for r in rows if r["controller"] == "pilim"
                 and r.get("thruster_lag_s", "") in ("", "0")]
        if pilim:
            ax.axhline(pilim[0], color="gray", linestyle="--", label="PILIM")
        ax.set_yscale("log")
        ax.set_xlabel("certainty c [%]")
        ax.set_ylabel(unit)
        ax.set_title(SCENARIO_TITLES.get(scenario, f"{scenario} disturbance"), fontsize="medium")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(loc="best")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "peak_vs_certainty.png"), dpi=110)
    plt.close(fig)


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    out = sys.argv[1]
    summary = read_csv(os.path.join(out, "summary.csv"))
    constraints = read_constraints(out)
    for name in sorted(os.listdir(out)):
        if name.endswith(".csv") and name not in ("summary.csv", "metrics.csv", "bench.csv", "constraints.csv"):
            plot_run(out, name[:-4], constraints.get(name[:-4], ()))
    for scenario in ("pitch", "surge"):
        if any(r["scenario"] == scenario for r in summary):
            plot_input_usage(out, scenario, f"{scenario}_mpc_c100", f"{scenario}_pilim")
    for scenario in ARM_SCENARIOS:
        if any(r["scenario"] == scenario for r in summary):
            plot_arm_input_usage(out, scenario, f"{scenario}_mpc_c100", f"{scenario}_pilim")
            plot_arm_wrench(out, f"{scenario}_open_loop")
    plot_peaks(out, summary)


if __name__ == "__main__":
    main()
