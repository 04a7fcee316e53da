"""The soak's figure (docs/results.md, "The node under load"): resident memory, the images
received and answered, and the command latency p50/p99 over the run, as one SVG, from the
JSON that `OMNISERVO_SOAK_OUT=FILE cargo test --release -p omniservo-cli --features ros2
--test soak` writes. Standard library only.

    python3 scripts/soak-figure.py SOAK.json OUT.svg
"""

import json
import sys

W, H, PAD = 720, 200, 48


def panel(y0, title, unit, series, t_max):
    """One chart at height y0: `series` is [(name, colour, [(t, value)])]."""
    values = [v for _, _, pts in series for _, v in pts if v is not None]
    top = max(values) * 1.1 if values and max(values) > 0 else 1.0
    sx = lambda t: PAD + (W - 2 * PAD) * t / t_max
    sy = lambda v: y0 + H - PAD + -(H - 2 * PAD) * v / top
    out = [f'<text x="{PAD}" y="{y0 + 20}" font-size="14">{title}</text>',
           f'<line x1="{PAD}" y1="{sy(0)}" x2="{W - PAD}" y2="{sy(0)}" stroke="black"/>',
           f'<line x1="{PAD}" y1="{sy(0)}" x2="{PAD}" y2="{sy(top)}" stroke="black"/>',
           f'<text x="{PAD - 4}" y="{sy(top) + 4}" font-size="11" text-anchor="end">{top:.0f}</text>',
           f'<text x="{PAD - 4}" y="{sy(0) + 4}" font-size="11" text-anchor="end">0</text>',
           f'<text x="{W - PAD}" y="{sy(0) + 16}" font-size="11" text-anchor="end">{t_max:.0f} s</text>',
           f'<text x="{PAD + 4}" y="{sy(top) - 4}" font-size="11">{unit}</text>']
    for k, (name, colour, pts) in enumerate(series):
        line = " ".join(f"{sx(t):.1f},{sy(v):.1f}" for t, v in pts if v is not None)
        out.append(f'<polyline fill="none" stroke="{colour}" stroke-width="1.5" points="{line}"/>')
        out.append(f'<text x="{W - PAD - 150}" y="{y0 + 20 + 14 * k}" font-size="12" fill="{colour}">{name}</text>')
    return out


def main(src, dst):
    doc = json.load(open(src))
    samples = doc["peer"]["samples"]
    t_max = max([s["t"] for s in samples] + [t for t, _ in doc["rss_kb"]] + [1.0])
    rss = [(t, kb / 1024) for t, kb in doc["rss_kb"]]
    get = lambda key: [(s["t"], s["intake"][key]) for s in samples]
    # The first command waits for the first match (hundreds of ms): the quantiles from 50 on.
    settled = lambda key: [(s["t"], s["intake"][key]) for s in samples if s["intake"]["answered"] >= 50]
    svg = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{3 * H}" font-family="sans-serif">',
           f'<rect width="{W}" height="{3 * H}" fill="white"/>']
    svg += panel(0, "resident memory of the node", "MB", [("VmRSS", "#1f77b4", rss)], t_max)
    svg += panel(H, "images", "count", [("received", "#1f77b4", get("received")),
                                        ("answered", "#2ca02c", get("answered"))], t_max)
    svg += panel(2 * H, "command latency, last 1000 commands", "ms",
                 [("p50", "#2ca02c", settled("latency_ms_p50")), ("p99", "#d62728", settled("latency_ms_p99"))],
                 t_max)
    svg.append("</svg>")
    open(dst, "w").write("\n".join(svg) + "\n")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
