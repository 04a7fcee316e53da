#!/usr/bin/env python3
"""Side-by-side tracker benchmark: omniservo's pyramidal LK against OpenCV's
calcOpticalFlowPyrLK on the same rendered frames, start points and parameters (21x21 window,
3 levels, 30 iterations, epsilon 0.01, forward-backward check 0.5 px), one thread each, errors
against the renderer's exact image motion. Each tracker runs REPEATS times, interleaved, and
the median of the runs' mean time per frame pair is printed (this machine's speed varies from
minute to minute; interleaving gives both the same conditions).

    pip install opencv-python-headless numpy
    cargo build --release
    python3 scripts/tracker-benchmark.py [path/to/omniservo]
"""
import csv
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import cv2
import numpy as np

BIN = sys.argv[1] if len(sys.argv) > 1 else "target/release/omniservo"
REPEATS = 5
SEQUENCES = {
    "forward (steps up to ~29 px)": ["--from", "1,-6,20", "--to", "0.4,-5.2,28", "--frames", "5"],
    "turn in place 30 deg, 1.5 deg steps": ["--from", "1,-6,20", "--to", "1,-6,50", "--frames", "21"],
}


def run(*args):
    return subprocess.run([BIN, *args], check=True, capture_output=True, text=True).stdout


def read_tracks(path):
    out = {}
    with open(path) as f:
        for r in csv.DictReader(f):
            out[(int(r["frame"]), r["id"])] = (float(r["u"]), float(r["v"]))
    return out


def opencv_tracks(frames, ids, p0):
    cv2.setNumThreads(1)
    params = dict(winSize=(21, 21), maxLevel=2,
                  criteria=(cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 30, 0.01))
    tracks, times = {}, []
    alive = {i: p for i, p in zip(ids, p0)}
    for k in range(1, len(frames)):
        keys = list(alive)
        if not keys:
            break
        pts = np.array([alive[i] for i in keys], dtype=np.float32).reshape(-1, 1, 2)
        t0 = time.perf_counter()
        nxt, st, _ = cv2.calcOpticalFlowPyrLK(frames[k - 1], frames[k], pts, None, **params)
        back, st2, _ = cv2.calcOpticalFlowPyrLK(frames[k], frames[k - 1], nxt, None, **params)
        times.append(1e3 * (time.perf_counter() - t0))
        fb = np.linalg.norm((back - pts).reshape(-1, 2), axis=1)
        alive = {}
        for i, p, s1, s2, e in zip(keys, nxt.reshape(-1, 2), st.ravel(), st2.ravel(), fb):
            if s1 and s2 and e <= 0.5:
                alive[i] = (float(p[0]), float(p[1]))
                tracks[(k, i)] = alive[i]
    return tracks, times


def errors(tracks, truth, k):
    e = [np.hypot(p[0] - truth[key][0], p[1] - truth[key][1])
         for key, p in tracks.items() if key[0] == k and key in truth]
    return (np.median(e), np.percentile(e, 90), len(e)) if e else (float("nan"),) * 2 + (0,)


def main():
    for name, traj in SEQUENCES.items():
        with tempfile.TemporaryDirectory() as d:
            d = Path(d)
            run("render", *traj, "--out", str(d / "frames"))
            track = ["track", str(d / "frames"), "--centre", "512,384", "--json", "--out", str(d / "ours")]
            ours = json.loads(run(*track))
            tracks = read_tracks(d / "ours" / "tracks.csv")
            start = {i: p for (k, i), p in tracks.items() if k == 0}
            with open(d / "corners.csv", "w") as f:
                f.write("id,u,v\n" + "".join(f"{i},{u},{v}\n" for i, (u, v) in start.items()))
            run("render", *traj, "--out", str(d / "frames"), "--truth", str(d / "corners.csv"))
            truth = read_tracks(d / "frames" / "truth.csv")
            files = sorted((d / "frames").glob("frame_*.png"))
            frames = [cv2.imread(str(f), cv2.IMREAD_GRAYSCALE) for f in files]
            ids = list(start)
            ours_ms, cv_ms = [], []
            for _ in range(REPEATS):
                ours_ms.append(json.loads(run(*track))["track_ms_per_frame"])
                cv_tracks, cv_times = opencv_tracks(frames, ids, [start[i] for i in ids])
                cv_ms.append(np.mean(cv_times))
            print(f"\n{name}: {len(ids)} start points, {len(frames)} frames")
            print(f"  time per frame pair (forward + backward, one thread), median of {REPEATS} "
                  f"interleaved runs [fastest, slowest]: omniservo {np.median(ours_ms):.2f} ms "
                  f"[{min(ours_ms):.2f}, {max(ours_ms):.2f}], OpenCV {np.median(cv_ms):.2f} ms "
                  f"[{min(cv_ms):.2f}, {max(cv_ms):.2f}]")
            print("  frame | omniservo median / p90 (tracked) | OpenCV median / p90 (tracked)   [px]")
            for k in range(1, len(frames)):
                a, b = errors(tracks, truth, k), errors(cv_tracks, truth, k)
                print(f"  {k:5d} | {a[0]:.3f} / {a[1]:.3f} ({a[2]:3d})        | {b[0]:.3f} / {b[1]:.3f} ({b[2]:3d})")


if __name__ == "__main__":
    main()
