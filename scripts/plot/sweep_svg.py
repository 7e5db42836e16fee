#!/usr/bin/env python3
"""A 1-D sweep of `fivebar sweep` (CSV) as an SVG line plot, one panel per column, with the
diverged points shaded and each panel's minimum marked. Standard library only (no matplotlib).

  scripts/plot/sweep_svg.py SWEEP.csv --x anti_windup.T2 --x-scale 1e3 --x-label "T2 [ms]" \
      --panel "cycle_time:1:cycle time [s]" --panel "area:1e6:distortion area [mm^2]" \
      --title "AWCA on severe" --out docs/tuning-t2-severe.svg

A panel is COLUMN:SCALE:LABEL (the values are multiplied by SCALE). Empty cells (a diverged
run's metrics, a cycle that never ended) are gaps in the line.
"""
import argparse
import csv
import html
import math
import sys


def read_rows(path):
    with open(path, newline="") as f:
        lines = [l for l in f if not l.startswith("#")]
    return list(csv.DictReader(lines))


def nice_ticks(lo, hi, n=5):
    if not (math.isfinite(lo) and math.isfinite(hi)) or hi <= lo:
        return [lo]
    raw = (hi - lo) / n
    mag = 10 ** math.floor(math.log10(raw))
    step = min((m * mag for m in (1, 2, 2.5, 5, 10) if m * mag >= raw), default=mag * 10)
    t = math.ceil(lo / step) * step
    out = []
    while t <= hi + 1e-9 * step:
        out.append(round(t, 12))
        t += step
    return out


def fmt(v):
    return ("%.4g" % v)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("csv")
    ap.add_argument("--x", required=True)
    ap.add_argument("--x-scale", type=float, default=1.0)
    ap.add_argument("--x-label", default=None)
    ap.add_argument("--panel", action="append", required=True)
    ap.add_argument("--title", default="")
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    rows = read_rows(a.csv)
    if not rows or a.x not in rows[0]:
        sys.exit("sweep_svg: no rows, or no column %r" % a.x)
    xs = [float(r[a.x]) * a.x_scale for r in rows]
    div = [r.get("diverged") == "1" for r in rows]
    W, left, right, top, ph, gap = 760, 80, 20, 40, 170, 45
    panels = [p.split(":", 2) for p in a.panel]
    H = top + len(panels) * (ph + gap) + 10
    x0, x1 = min(xs), max(xs)
    sx = lambda x: left + (x - x0) / (x1 - x0 or 1) * (W - left - right)
    svg = ['<svg xmlns="http://www.w3.org/2000/svg" width="%d" height="%d" font-family="sans-serif" font-size="12">' % (W, H),
           '<defs><pattern id="hatch" width="6" height="6" patternUnits="userSpaceOnUse" patternTransform="rotate(45)">'
           '<line x1="0" y1="0" x2="0" y2="6" stroke="#d33" stroke-width="2" opacity="0.5"/></pattern></defs>',
           '<rect width="100%" height="100%" fill="white"/>',
           '<text x="%d" y="22" font-size="15" font-weight="bold">%s</text>' % (left, html.escape(a.title))]
    # The diverged spans: from half a step before the first to half a step after the last.
    spans, i = [], 0
    while i < len(xs):
        if div[i]:
            j = i
            while j + 1 < len(xs) and div[j + 1]:
                j += 1
            lo = xs[i] - (xs[i + 1] - xs[i]) / 2 if i + 1 < len(xs) else xs[i]
            hi = xs[j] + (xs[j + 1] - xs[j]) / 2 if j + 1 < len(xs) else xs[j]
            spans.append((max(lo, x0), min(hi, x1)))
            i = j + 1
        else:
            i += 1
    for k, (col, scale, label) in enumerate(panels):
        y_top = top + k * (ph + gap)
        vals = []
        for r in rows:
            c = r.get(col, "")
            vals.append(float(c) * float(scale) if c not in ("", None) else None)
        fin = [v for v in vals if v is not None]
        if not fin:
            continue
        lo, hi = min(fin), max(fin)
        pad = (hi - lo) * 0.08 or abs(hi) * 0.1 or 1
        lo, hi = lo - pad, hi + pad
        sy = lambda v: y_top + ph - (v - lo) / (hi - lo) * ph
        svg.append('<rect x="%d" y="%d" width="%d" height="%d" fill="none" stroke="#888"/>' % (left, y_top, W - left - right, ph))
        for s0, s1 in spans:
            svg.append('<rect x="%.1f" y="%d" width="%.1f" height="%d" fill="url(#hatch)"/>' % (sx(s0), y_top, sx(s1) - sx(s0), ph))
            if k == 0:
                svg.append('<text x="%.1f" y="%d" fill="#b22" text-anchor="middle">diverged</text>' % ((sx(s0) + sx(s1)) / 2, y_top + 16))
        for t in nice_ticks(lo, hi):
            svg.append('<line x1="%d" x2="%d" y1="%.1f" y2="%.1f" stroke="#eee"/>' % (left, W - right, sy(t), sy(t)))
            svg.append('<text x="%d" y="%.1f" text-anchor="end">%s</text>' % (left - 5, sy(t) + 4, fmt(t)))
        for t in nice_ticks(x0, x1, 8):
            svg.append('<text x="%.1f" y="%d" text-anchor="middle">%s</text>' % (sx(t), y_top + ph + 15, fmt(t)))
        svg.append('<text x="15" y="%d" transform="rotate(-90 15 %d)" text-anchor="middle">%s</text>'
                   % (y_top + ph // 2, y_top + ph // 2, html.escape(label)))
        path, pen = [], False
        for x, v in zip(xs, vals):
            if v is None:
                pen = False
                continue
            path.append(("L" if pen else "M") + "%.1f,%.1f" % (sx(x), sy(v)))
            pen = True
        svg.append('<path d="%s" fill="none" stroke="#1f5fa8" stroke-width="2"/>' % " ".join(path))
        for x, v in zip(xs, vals):
            if v is not None:
                svg.append('<circle cx="%.1f" cy="%.1f" r="2.2" fill="#1f5fa8"/>' % (sx(x), sy(v)))
        im = min((i for i, v in enumerate(vals) if v is not None), key=lambda i: vals[i])
        svg.append('<circle cx="%.1f" cy="%.1f" r="5" fill="none" stroke="#e08000" stroke-width="2"/>' % (sx(xs[im]), sy(vals[im])))
        svg.append('<text x="%.1f" y="%.1f" fill="#b06000">min %s at %s</text>'
                   % (min(sx(xs[im]) + 8, W - right - 150), sy(vals[im]) - 8, fmt(vals[im]), fmt(xs[im])))
    svg.append('<text x="%d" y="%d" text-anchor="middle">%s</text>'
               % ((left + W - right) // 2, H - 2, html.escape(a.x_label or a.x)))
    svg.append("</svg>")
    with open(a.out, "w") as f:
        f.write("\n".join(svg) + "\n")


if __name__ == "__main__":
    main()
