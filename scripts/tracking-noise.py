#!/usr/bin/env python3
"""How our tracker's error behaves in time (docs/peers.md, "Tracking noise"): rendered frames of
a robot driving at 10 Hz, the tracker's tracks of its own first-frame features against the
renderer's exact image motion of those pixels, and per sequence the error's spread, its lag-1
autocorrelation from frame to frame, and the correlation time that gives at 10 Hz
(tau = -0.1 s / ln rho). Pure Python: only the omniservo binary is needed.

    cargo build --release
    python3 scripts/tracking-noise.py [path/to/omniservo]
"""
import csv
import json
import math
import subprocess
import sys
import tempfile
from pathlib import Path

BIN = sys.argv[1] if len(sys.argv) > 1 else "target/release/omniservo"
DT = 0.1
SEQUENCES = {
    "straight ahead, 0.3 m/s": ["--from", "1,-6,20", "--to", "0.384,-4.309,20", "--frames", "61"],
    "turning, 0.3 m/s and 5 deg/s": ["--from", "1,-6,20", "--to", "0.2,-4.4,50", "--frames", "61"],
    "turning in place, 5 deg/s": ["--from", "1,-6,20", "--to", "1,-6,50", "--frames", "61"],
}


def run(*args):
    return subprocess.run([BIN, *args], check=True, capture_output=True, text=True).stdout


def read_tracks(path):
    out = {}
    with open(path) as f:
        for r in csv.DictReader(f):
            out[(int(r["frame"]), r["id"])] = (float(r["u"]), float(r["v"]))
    return out


def stats(errors):
    """errors: {id: [(k, du, dv), ...]} -> rms, lag-1 autocorrelation, features, samples."""
    sq = lag = 0.0
    n = pairs = 0
    for series in errors.values():
        series.sort()
        for c in (1, 2):
            prev = None
            for s in series:
                e = s[c]
                sq += e * e
                n += 1
                if prev is not None and s[0] == prev[0] + 1:
                    lag += e * prev[c]
                    pairs += 1
                prev = s
    rms = math.sqrt(sq / max(n, 1))
    rho = lag / sq if sq > 0 else float("nan")
    return rms, rho, len(errors), n


def main():
    for name, traj in SEQUENCES.items():
        with tempfile.TemporaryDirectory() as d:
            d = Path(d)
            run("render", *traj, "--out", str(d / "frames"))
            run("track", str(d / "frames"), "--centre", "512,384", "--json", "--out", str(d / "ours"))
            tracks = read_tracks(d / "ours" / "tracks.csv")
            start = {i: p for (k, i), p in tracks.items() if k == 0}
            with open(d / "corners.csv", "w") as f:
                f.write("id,u,v\n" + "".join(f"{i},{u},{v}\n" for i, (u, v) in start.items()))
            run("render", *traj, "--out", str(d / "frames"), "--truth", str(d / "corners.csv"))
            truth = read_tracks(d / "frames" / "truth.csv")
            errors = {}
            by_frame = {}
            for (k, i), p in tracks.items():
                if k == 0 or (k, i) not in truth:
                    continue
                t = truth[(k, i)]
                errors.setdefault(i, []).append((k, p[0] - t[0], p[1] - t[1]))
                by_frame.setdefault(k, []).append(math.hypot(p[0] - t[0], p[1] - t[1]))
            rms, rho, features, n = stats(errors)
            tau = -DT / math.log(rho) if 0 < rho < 1 else float("inf")
            print(f"{name}: {features} features, {n} samples (u and v)")
            print(f"  error per coordinate: rms {rms:.3f} px; lag-1 autocorrelation {rho:.3f}; "
                  f"correlation time at 10 Hz {tau:.1f} s")
            for k in (1, 5, 10, 20, 40, 60):
                if k in by_frame:
                    e = sorted(by_frame[k])
                    print(f"  frame {k:2d}: median {e[len(e) // 2]:.3f} px over {len(e)} tracks")


if __name__ == "__main__":
    main()
