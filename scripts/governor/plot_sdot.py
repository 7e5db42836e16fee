#!/usr/bin/env python3
"""Plots the governor's path speed sdot(t) of one or more trace CSVs (fivebar's trace, column
`sdot`) as an SVG, with the positions x(t), y(t) and x_ref(t), y_ref(t) above it.

    scripts/governor/plot_sdot.py OUT.svg TRACE.csv[:label] [TRACE.csv[:label] ...]

Two panels on a shared time axis: the positions (solid: the measured x, y; dashed: the governed
reference x_ref, y_ref), and the path speed sdot below. Ticks at round values (steps 1, 2, 5
times a power of ten); the legend stands above the plot, outside the curves' area; the curves of
x and y are named at their end, right of the plot. Standard library only (no matplotlib). The
input is bounded: at most 2e7 rows are read. The output is written atomically."""
import csv
import math
import os
import sys

MAX_ROWS = 20_000_000
MAX_POINTS = 1500  # polyline vertices per curve, about (the rows are thinned beyond that)
COLORS = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd"]
FONT_TICK, FONT_LABEL, FONT_LEGEND = 13, 14, 13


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
    if not cols["t"]:
        sys.exit(f"{path}: no rows")
    return cols


def nice_step(span, target):
    """The step 1, 2 or 5 times a power of ten whose interval count over span is the nearest to
    `target` (on a log scale)."""
    raw = span / max(target, 1)
    p = 10.0 ** math.floor(math.log10(raw))
    return min((m * p for m in (1, 2, 5, 10)), key=lambda s: abs(math.log(s / raw)))


def ticks(lo, hi, target):
    """The round values within [lo, hi] and the number of decimals they need."""
    step = nice_step(hi - lo, target)
    k0, k1 = math.ceil(lo / step - 1e-9), math.floor(hi / step + 1e-9)
    decimals = max(0, -math.floor(math.log10(step) + 1e-9))
    return [k * step for k in range(k0, k1 + 1)], decimals


def fmt(v, decimals):
    s = f"{v:.{decimals}f}"
    if float(s) == 0:
        s = f"{0:.{decimals}f}"  # no "-0.0"
    return s.replace("-", "\u2212")


class Panel:
    def __init__(self, x, y, w, h, t0, t1, v0, v1):
        self.x, self.y, self.w, self.h = x, y, w, h
        self.t0, self.t1, self.v0, self.v1 = t0, t1, v0, v1

    def px(self, t):
        return self.x + (t - self.t0) / (self.t1 - self.t0) * self.w

    def py(self, v):
        return self.y + self.h - (v - self.v0) / (self.v1 - self.v0) * self.h

    def polyline(self, ts, vs, color, width, dash=None):
        # Thinned to buckets of `step` rows, each drawn by its lowest and highest row (in their
        # order), so that a fast oscillation shows as its envelope, not as an alias of it.
        step = max(1, math.ceil(2 * len(ts) / MAX_POINTS))
        idx = []
        for b in range(0, len(ts), step):
            rows = range(b, min(b + step, len(ts)))
            lo, hi = min(rows, key=lambda i: vs[i]), max(rows, key=lambda i: vs[i])
            idx += sorted({lo, hi})
        idx = [0] + idx + [len(ts) - 1]
        pts = " ".join(f"{self.px(ts[i]):.1f},{self.py(vs[i]):.1f}" for i in idx)
        d = f' stroke-dasharray="{dash}"' if dash else ""
        return (f'<polyline fill="none" stroke="{color}" stroke-width="{width}"{d} '
                f'stroke-linejoin="round" points="{pts}"/>')

    def frame(self, tticks, vticks, vdec, ylabel, tlabels=None):
        out = []
        for t in tticks[0]:
            p = self.px(t)
            out.append(f'<line x1="{p:.1f}" x2="{p:.1f}" y1="{self.y}" y2="{self.y + self.h}" '
                       f'stroke="#e6e6e6"/>')
        for v in vticks:
            p = self.py(v)
            out.append(f'<line x1="{self.x}" x2="{self.x + self.w}" y1="{p:.1f}" y2="{p:.1f}" '
                       f'stroke="#e6e6e6"/>')
            out.append(f'<line x1="{self.x - 5}" x2="{self.x}" y1="{p:.1f}" y2="{p:.1f}" '
                       f'stroke="#444"/>')
            out.append(f'<text x="{self.x - 8}" y="{p + FONT_TICK * 0.35:.1f}" text-anchor="end" '
                       f'font-size="{FONT_TICK}">{fmt(v, vdec)}</text>')
        for t in tticks[0]:
            p = self.px(t)
            out.append(f'<line x1="{p:.1f}" x2="{p:.1f}" y1="{self.y + self.h}" '
                       f'y2="{self.y + self.h + 5}" stroke="#444"/>')
            if tlabels:
                out.append(f'<text x="{p:.1f}" y="{self.y + self.h + 8 + FONT_TICK}" '
                           f'text-anchor="middle" font-size="{FONT_TICK}">'
                           f'{fmt(t, tticks[1])}</text>')
        out.append(f'<rect x="{self.x}" y="{self.y}" width="{self.w}" height="{self.h}" '
                   f'fill="none" stroke="#444"/>')
        lx, ly = self.x - 58, self.y + self.h / 2
        out.append(f'<text x="{lx}" y="{ly}" font-size="{FONT_LABEL}" text-anchor="middle" '
                   f'transform="rotate(-90 {lx} {ly})">{ylabel}</text>')
        return out


def legend(x, y, right, traces):
    """Rows above the plot: a swatch per trace, then the two line styles; an item that would
    pass `right` starts a new row. Returns the SVG elements and the number of rows."""
    items = [(label, COLORS[i % len(COLORS)], 3, None) for i, (label, _) in enumerate(traces)]
    items += [("measured x, y", "#555", 1.6, None),
              ("governed reference x_ref, y_ref", "#555", 1.6, "5 3")]
    out, cx, row = [], x, 0
    for text, col, width, dash in items:
        w = 32 + 0.6 * FONT_LEGEND * len(text)
        if cx > x and cx + w > right:
            cx, row = x, row + 1
        ly = y + row * (FONT_LEGEND + 8)
        d = f' stroke-dasharray="{dash}"' if dash else ""
        out.append(f'<line x1="{cx}" x2="{cx + 26}" y1="{ly}" y2="{ly}" stroke="{col}" '
                   f'stroke-width="{width}"{d}/>')
        out.append(f'<text x="{cx + 32}" y="{ly + FONT_LEGEND * 0.35:.1f}" '
                   f'font-size="{FONT_LEGEND}">{text}</text>')
        cx += w + 22
    return out, row + 1


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    out_path, inputs = sys.argv[1], sys.argv[2:]
    traces = []
    for arg in inputs:
        path, _, label = arg.partition(":")
        traces.append((label or path, read(path)))
    t0, t1 = 0.0, max(tr["t"][-1] for _, tr in traces)
    allp = [v for _, tr in traces for c in ("x", "y", "x_ref", "y_ref") for v in tr[c]]
    lo, hi = min(allp), max(allp)
    pad = 0.05 * (hi - lo or 1.0)
    p0, p1 = lo - pad, hi + pad
    W, left, right = 900, 96, 44
    leg, rows = legend(left, 34, W - right, traces)
    y0 = 64 + (rows - 1) * (FONT_LEGEND + 8)
    H = y0 + 576
    top = Panel(left, y0, W - left - right, 300, t0, t1, p0, p1)
    bot = Panel(left, y0 + 328, W - left - right, 170, t0, t1, 0.0, 1.08)
    tt = ticks(t0, t1, 8)
    svg = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" '
           f'viewBox="0 0 {W} {H}" font-family="DejaVu Sans, Verdana, sans-serif" fill="#222">',
           f'<rect width="{W}" height="{H}" fill="white"/>']
    pt, pdec = ticks(p0, p1, 6)
    st, sdec = ticks(0.0, 1.0, 5)
    svg += top.frame(tt, pt, pdec, "position (m)")
    svg += bot.frame(tt, st, sdec, "path speed \u1e61 (1)", tlabels=True)
    for i, (_, tr) in enumerate(traces):
        col = COLORS[i % len(COLORS)]
        for c, dash in (("x", None), ("y", None), ("x_ref", "5 3"), ("y_ref", "5 3")):
            svg.append(top.polyline(tr["t"], tr[c], col, 1.4, dash))
        svg.append(bot.polyline(tr["t"], tr["sdot"], col, 1.8))
    # x and y named at the end of the longest trace, right of the plot area.
    longest = max((tr for _, tr in traces), key=lambda tr: tr["t"][-1])
    for c in ("x", "y"):
        py = top.py(longest[c][-1])
        svg.append(f'<text x="{top.x + top.w + 8}" y="{py + FONT_LABEL * 0.35:.1f}" '
                   f'font-size="{FONT_LABEL}" font-style="italic">{c}</text>')
    svg += leg
    svg.append(f'<text x="{bot.x + bot.w / 2}" y="{bot.y + bot.h + 48}" text-anchor="middle" '
               f'font-size="{FONT_LABEL}">time t (s)</text>')
    svg.append("</svg>")
    tmp = f"{out_path}.tmp{os.getpid()}"
    with open(tmp, "w") as f:
        f.write("\n".join(svg) + "\n")
    os.replace(tmp, out_path)


if __name__ == "__main__":
    main()
