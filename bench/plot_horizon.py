#!/usr/bin/env python3
"""Draws the cost of a controller step against the prediction horizon N (docs/solver.md §4b) as
an SVG, from the CSV holdfast-bench-horizon writes: the step's median and worst over the recovery
states [in 60x60 mat-vecs of the same run] and the workspace [KiB], both on log axes, one line per
vehicle for the dense horizon (every step its own input) and a marker per move-blocked controller.
Standard library only (no matplotlib on the target machines).

Usage: python3 bench/plot_horizon.py results.csv docs/horizon_cost.svg
"""
import csv
import math
import sys

WIDTH, HEIGHT = 900, 380
PANEL_W, PANEL_H = 340, 260
MARGIN_L, MARGIN_T = 70, 50
COLOURS = {"koch2017": "#1f77b4", "bluerov2_heavy": "#d62728"}


def vehicle(name):
    return "bluerov2_heavy" if name.startswith("bluerov2_heavy") else "koch2017"


def log_ticks(lo, hi):
    return [10.0 ** e for e in range(math.floor(math.log10(lo)), math.ceil(math.log10(hi)) + 1)]


def panel(out, x0, title, ylabel, rows, key, worst_key=None):
    xs = [10, 20, 40, 80]
    values = [float(r[key]) for r in rows] + ([float(r[worst_key]) for r in rows] if worst_key else [])
    y_lo, y_hi = 10.0 ** math.floor(math.log10(min(values))), 10.0 ** math.ceil(math.log10(max(values)))
    x_of = lambda n: x0 + (math.log2(n) - math.log2(10)) / (math.log2(80) - math.log2(10)) * PANEL_W
    y_of = lambda v: MARGIN_T + PANEL_H - (math.log10(v) - math.log10(y_lo)) / (math.log10(y_hi) - math.log10(y_lo)) * PANEL_H
    out.append(f'<rect x="{x0}" y="{MARGIN_T}" width="{PANEL_W}" height="{PANEL_H}" fill="none" stroke="#444"/>')
    out.append(f'<text x="{x0 + PANEL_W / 2}" y="{MARGIN_T - 18}" text-anchor="middle" font-weight="bold">{title}</text>')
    for n in xs:
        out.append(f'<line x1="{x_of(n):.1f}" y1="{MARGIN_T + PANEL_H}" x2="{x_of(n):.1f}" y2="{MARGIN_T + PANEL_H + 5}" stroke="#444"/>')
        out.append(f'<text x="{x_of(n):.1f}" y="{MARGIN_T + PANEL_H + 20}" text-anchor="middle">{n}</text>')
    out.append(f'<text x="{x0 + PANEL_W / 2}" y="{MARGIN_T + PANEL_H + 40}" text-anchor="middle">horizon N (steps)</text>')
    for t in log_ticks(y_lo, y_hi):
        if y_lo <= t <= y_hi:
            out.append(f'<line x1="{x0}" y1="{y_of(t):.1f}" x2="{x0 + PANEL_W}" y2="{y_of(t):.1f}" stroke="#ddd"/>')
            out.append(f'<text x="{x0 - 6}" y="{y_of(t) + 4:.1f}" text-anchor="end">{t:g}</text>')
    out.append(f'<text x="{x0 - 50}" y="{MARGIN_T + PANEL_H / 2}" text-anchor="middle" '
               f'transform="rotate(-90 {x0 - 50} {MARGIN_T + PANEL_H / 2})">{ylabel}</text>')
    for v, colour in COLOURS.items():
        dense = sorted((int(r["N"]), r) for r in rows if vehicle(r["controller"]) == v and r["N"] == r["blocks"])
        for k, series in ((key, "none"), (worst_key, "4 3")):
            if k is None or len(dense) < 1:
                continue
            points = " ".join(f"{x_of(n):.1f},{y_of(float(r[k])):.1f}" for n, r in dense)
            out.append(f'<polyline points="{points}" fill="none" stroke="{colour}" stroke-width="2" stroke-dasharray="{series}"/>')
            for n, r in dense:
                out.append(f'<circle cx="{x_of(n):.1f}" cy="{y_of(float(r[k])):.1f}" r="3.5" fill="{colour}"/>')
        for r in rows:
            if vehicle(r["controller"]) == v and r["N"] != r["blocks"]:
                for k in (key, worst_key):
                    if k is None:
                        continue
                    cx, cy = x_of(int(r["N"])), y_of(float(r[k]))
                    out.append(f'<rect x="{cx - 5:.1f}" y="{cy - 5:.1f}" width="10" height="10" fill="white" stroke="{colour}" stroke-width="2"/>')


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    with open(sys.argv[1], newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit(f"plot_horizon.py: {sys.argv[1]} has no rows (write it with holdfast-bench-horizon results.csv)")
    for r in rows:
        r["workspace_kib"] = str(int(r["workspace_bytes"]) / 1024.0)
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{WIDTH}" height="{HEIGHT}" font-family="sans-serif" font-size="12">',
           f'<rect width="{WIDTH}" height="{HEIGHT}" fill="white"/>']
    panel(out, MARGIN_L, "cold step over 40 recovery states", "median (solid) / worst (dashed) [mat-vecs]", rows,
          "median_mv", "worst_mv")
    panel(out, MARGIN_L + PANEL_W + 120, "workspace (RAM)", "KiB", rows, "workspace_kib")
    legend_y = HEIGHT - 12
    out.append(f'<circle cx="{MARGIN_L}" cy="{legend_y - 4}" r="4" fill="{COLOURS["koch2017"]}"/>'
               f'<text x="{MARGIN_L + 8}" y="{legend_y}">koch2017 (6 inputs)</text>')
    out.append(f'<circle cx="{MARGIN_L + 160}" cy="{legend_y - 4}" r="4" fill="{COLOURS["bluerov2_heavy"]}"/>'
               f'<text x="{MARGIN_L + 168}" y="{legend_y}">BlueROV2 Heavy (8 inputs)</text>')
    out.append(f'<rect x="{MARGIN_L + 350}" y="{legend_y - 9}" width="10" height="10" fill="white" stroke="#444" stroke-width="2"/>'
               f'<text x="{MARGIN_L + 366}" y="{legend_y}">N = 80 in 10 move blocks (lines: every step its own input)</text>')
    out.append("</svg>")
    with open(sys.argv[2], "w") as f:
        f.write("\n".join(out) + "\n")


if __name__ == "__main__":
    main()
