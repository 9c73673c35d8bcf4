#!/usr/bin/python3
"""Plots the Appendix A.2 runs written by holdfast-appendix-a2, in the layout of the thesis figures.

    /usr/bin/python3 scripts/plot_appendix_a2.py OUT_DIR

Reads OUT_DIR/surge_max_thrust.csv and OUT_DIR/drop_dive.csv (columns t,u,v,w,p,q,r,x,y,z,phi,
theta,psi; SI units, angles in rad) and writes OUT_DIR/surge_max_thrust.png (Fig. A.3: surge
velocity and x) and OUT_DIR/drop_dive.png (Fig. A.15: x, y, z and phi, theta, psi in degrees).
Needs Debian's python3-matplotlib; uses the Agg backend (no display).
"""

import csv
import math
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after the backend is chosen)


def read_columns(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise SystemExit(f"plot_appendix_a2.py: {path} has no data rows")
    return {name: [float(row[name]) for row in rows] for name in rows[0]}


def degrees(values):
    return [math.degrees(v) for v in values]


def two_panels(title):
    figure, (left, right) = plt.subplots(1, 2, figsize=(10, 3.6), constrained_layout=True)
    figure.suptitle(title)
    for axes in (left, right):
        axes.grid(True, linewidth=0.5, alpha=0.6)
        axes.set_xlabel("time [s]")
    return figure, left, right


def plot_surge(out_dir):
    data = read_columns(out_dir / "surge_max_thrust.csv")
    figure, left, right = two_panels("Surge under maximum thrust, F1 = F2 = 50 N (cf. Fig. A.3)")
    left.plot(data["t"], data["u"], label="surge u")
    left.set_ylabel("velocity [m/s]")
    right.plot(data["t"], data["x"], label="x (north)")
    right.set_ylabel("position [m]")
    for axes in (left, right):
        axes.legend(loc="lower right")
        axes.set_xlim(data["t"][0], data["t"][-1])
    figure.savefig(out_dir / "surge_max_thrust.png", dpi=120)
    plt.close(figure)


def plot_drop_dive(out_dir):
    data = read_columns(out_dir / "drop_dive.csv")
    figure, left, right = two_panels("Drop-dive: 3 m/s down at -45 deg pitch, no thrust (cf. Fig. A.15)")
    left.axhline(0.0, color="grey", linewidth=0.8, linestyle=":", label="surface")
    for name, label, style in (("x", "x (north)", "-"), ("y", "y (east)", "--"), ("z", "z (depth)", "-")):
        left.plot(data["t"], data[name], style, label=label)
    left.set_ylabel("position [m]")
    for name, label, style in (("phi", "roll phi", "-"), ("theta", "pitch theta", "-"), ("psi", "yaw psi", "--")):
        right.plot(data["t"], degrees(data[name]), style, label=label)
    right.set_ylabel("orientation [deg]")
    left.legend(loc="center right")  # clear of z, which surfaces in the lower right
    right.legend(loc="lower right")
    for axes in (left, right):
        axes.set_xlim(data["t"][0], data["t"][-1])
    figure.savefig(out_dir / "drop_dive.png", dpi=120)
    plt.close(figure)


def main(argv):
    if len(argv) != 2:
        raise SystemExit(__doc__)
    out_dir = pathlib.Path(argv[1])
    plot_surge(out_dir)
    plot_drop_dive(out_dir)


if __name__ == "__main__":
    main(sys.argv)
