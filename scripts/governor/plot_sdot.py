#!/usr/bin/env python3
"""Plots the governor's path speed sdot(t) of one or more trace CSVs (fivebar's trace, column
`sdot`) as an SVG, with the positions x(t), y(t) and x_ref(t), y_ref(t) above it.

    scripts/governor/plot_sdot.py OUT.svg TRACE.csv[:label] [TRACE.csv[:label] ...]

Standard library only (no matplotlib). The input is bounded: at most 2e7 rows are read."""
import csv
import sys

MAX_ROWS = 20_000_000
COLORS = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd"]


def read(path):
    cols = {"t": [], "sdot": [], "x": [], "y": [], "x_ref": [], "y_ref": []}
    with open(path, newline="") as f:
        r = csv.DictReader(f)
        missing = [c for c in cols if c not in (r.fieldnames or [])]
        if missing:
            sys.exit(f"{path}: no column {', '.join(missing)} (a trace CSV of fivebar?)")
        for i, row in enumerate(r):
            if i >= MAX_ROWS:
                sys.exit(f"{path}: more than {MAX_ROWS} rows")
            for c in cols:
                cols[c].append(float(row[c]))
    return cols


def polyline(ts, vs, t0, t1, v0, v1, box, color, width=1.5, dash=None, step=1):
    x, y, w, h = box
    pts = []
    for i in range(0, len(ts), step):
        px = x + (ts[i] - t0) / (t1 - t0) * w
        py = y + h - (vs[i] - v0) / (v1 - v0) * h
        pts.append(f"{px:.1f},{py:.1f}")
    d = f' stroke-dasharray="{dash}"' if dash else ""
    return (f'<polyline fill="none" stroke="{color}" stroke-width="{width}"{d} '
            f'points="{" ".join(pts)}"/>')


def axes(box, t0, t1, v0, v1, ylabel, yticks):
    x, y, w, h = box
    out = [f'<rect x="{x}" y="{y}" width="{w}" height="{h}" fill="none" stroke="#444"/>']
    for v in yticks:
        py = y + h - (v - v0) / (v1 - v0) * h
        out.append(f'<line x1="{x}" x2="{x + w}" y1="{py:.1f}" y2="{py:.1f}" stroke="#ddd"/>')
        out.append(f'<text x="{x - 6}" y="{py + 4:.1f}" text-anchor="end" font-size="11">{v:g}</text>')
    n = 10
    for k in range(n + 1):
        tv = t0 + (t1 - t0) * k / n
        px = x + w * k / n
        out.append(f'<line x1="{px:.1f}" x2="{px:.1f}" y1="{y}" y2="{y + h}" stroke="#eee"/>')
        out.append(f'<text x="{px:.1f}" y="{y + h + 14}" text-anchor="middle" font-size="11">{tv:.2f}</text>')
    out.append(f'<text x="{x - 44}" y="{y + h / 2}" font-size="12" transform="rotate(-90 {x - 44} {y + h / 2})" '
               f'text-anchor="middle">{ylabel}</text>')
    return out


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    out_path, inputs = sys.argv[1], sys.argv[2:]
    traces = []
    for arg in inputs:
        path, _, label = arg.partition(":")
        traces.append((label or path, read(path)))
    t0 = 0.0
    t1 = max(tr["t"][-1] for _, tr in traces)
    W, H = 760, 520
    top = (70, 40, 660, 230)
    bot = (70, 330, 660, 140)
    allp = [v for _, tr in traces for c in ("x", "y", "x_ref", "y_ref") for v in tr[c]]
    p0, p1 = min(allp) - 0.01, max(allp) + 0.01
    svg = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" '
           f'font-family="sans-serif">', f'<rect width="{W}" height="{H}" fill="white"/>']
    pt = [round(p0 + (p1 - p0) * k / 4, 3) for k in range(5)]
    svg += axes(top, t0, t1, p0, p1, "position (m)", pt)
    svg += axes(bot, t0, t1, 0, 1.05, "sdot", [0, 0.25, 0.5, 0.75, 1])
    for i, (label, tr) in enumerate(traces):
        col = COLORS[i % len(COLORS)]
        step = max(1, len(tr["t"]) // 800)
        for c, dash in (("x", None), ("y", None), ("x_ref", "4 3"), ("y_ref", "4 3")):
            svg.append(polyline(tr["t"], tr[c], t0, t1, p0, p1, top, col, 1.2, dash, step))
        svg.append(polyline(tr["t"], tr["sdot"], t0, t1, 0, 1.05, bot, col, 1.8, None, step))
        svg.append(f'<text x="{top[0] + 10}" y="{top[1] + 16 + 16 * i}" font-size="12" fill="{col}">'
                   f'{label} (solid: x, y; dashed: x_ref, y_ref)</text>')
    svg.append(f'<text x="{bot[0] + bot[2] / 2}" y="{bot[1] + bot[3] + 32}" text-anchor="middle" '
               f'font-size="12">t (s)</text>')
    svg.append("</svg>")
    with open(out_path + ".tmp", "w") as f:
        f.write("\n".join(svg) + "\n")
    import os
    os.replace(out_path + ".tmp", out_path)


if __name__ == "__main__":
    main()
