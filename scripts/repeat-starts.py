#!/usr/bin/env python3
"""Repeats a route from N starts within 1 m of it at any heading (docs/teach-repeat.md,
"Studies"): each start drawn at a uniform distance along the taught path, a uniform offset
within 1 m, a uniform heading, clear of walls and boxes by 0.3 m; `omniservo repeat --start`
for each, JOBS at a time; a CSV row per start and a summary on stdout.

usage: scripts/repeat-starts.py ROUTE --world FILE [--starts 20] [--seed 1] [--jobs 2]
       [--out CSV] [--bin omniservo]
"""
import argparse, csv, json, math, random, subprocess, sys, tomllib
from concurrent.futures import ThreadPoolExecutor


def taught(route):
    with open(f"{route}/taught.csv") as f:
        return [(float(r["x"]), float(r["y"])) for r in csv.DictReader(f)]


def footprints(world):
    with open(world, "rb") as f:
        w = tomllib.load(f)
    boxes = [((b["min"][0], b["max"][0]), (b["min"][1], b["max"][1])) for b in w.get("boxes", [])]
    for wall in w.get("walls", []):
        (x0, y0), (x1, y1) = wall["from"], wall["to"]
        t = wall.get("thickness", 0.15) / 2
        boxes.append(((min(x0, x1) - t, max(x0, x1) + t), (min(y0, y1) - t, max(y0, y1) + t)))
    return w["bounds"], boxes, w.get("walls", [])


def free(x, y, bounds, boxes, walls, r=0.3):
    if not (bounds["x"][0] + r < x < bounds["x"][1] - r and bounds["y"][0] + r < y < bounds["y"][1] - r):
        return False
    for (bx, by), wall in zip(boxes, [None] * (len(boxes) - len(walls)) + walls):
        dx = max(bx[0] - x, x - bx[1], 0.0)
        dy = max(by[0] - y, y - by[1], 0.0)
        if math.hypot(dx, dy) < r:
            # A wall's door leaves a gap.
            if wall is not None and in_door(x, y, wall):
                continue
            return False
    return True


def in_door(x, y, wall):
    (x0, y0), (x1, y1) = wall["from"], wall["to"]
    along = 0 if y0 == y1 else 1
    a0, a1, p = ((x0, x1, x) if along == 0 else (y0, y1, y))
    for d in wall.get("doors", []):
        c = a0 + d["at"] * (1 if a1 > a0 else -1)
        if abs(p - c) < d["width"] / 2 - 0.3:
            return True
    return False


def starts(route, world, n, seed):
    path = taught(route)
    s = [0.0]
    for a, b in zip(path, path[1:]):
        s.append(s[-1] + math.dist(a, b))
    bounds, boxes, walls = footprints(world)
    rng = random.Random(seed)
    out = []
    while len(out) < n:
        d = rng.uniform(0.0, s[-1] - 5.0)
        i = next(k for k in range(1, len(s)) if s[k] >= d)
        (ax, ay), (bx, by) = path[i - 1], path[i]
        r, a = math.sqrt(rng.random()), rng.uniform(0, 2 * math.pi)
        x, y = ax + r * math.cos(a), ay + r * math.sin(a)
        if free(x, y, bounds, boxes, walls):
            out.append((x, y, rng.uniform(-180.0, 180.0), d))
    return out


def run(binary, route, world, start):
    x, y, phi, _ = start
    cmd = [binary, "repeat", route, "--world", world, "--json", "--start", f"{x:.3f},{y:.3f},{phi:.1f}"]
    p = subprocess.run(cmd, capture_output=True, text=True)
    try:
        return json.loads(p.stdout)
    except json.JSONDecodeError:
        return {"outcome": "error", "reason": p.stderr.strip()}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("route")
    ap.add_argument("--world", required=True)
    ap.add_argument("--starts", type=int, default=20)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out")
    ap.add_argument("--bin", default="omniservo")
    a = ap.parse_args()
    todo = starts(a.route, a.world, a.starts, a.seed)
    with ThreadPoolExecutor(a.jobs) as pool:
        results = list(pool.map(lambda s: run(a.bin, a.route, a.world, s), todo))
    keys = ["outcome", "failure_kind", "cross_track_rmse_m", "cross_track_max_m", "final_position_error_m",
            "final_heading_error_deg", "joined_key", "join_error_m", "distance_m"]
    rows = [dict(zip(["x", "y", "phi_deg", "along_m"], s)) | {k: r.get(k) for k in keys} | {"reason": r.get("reason")}
            for s, r in zip(todo, results)]
    if a.out:
        with open(a.out, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
    ok = [r for r in rows if r["outcome"] == "reached"]
    print(f"{len(ok)}/{len(rows)} joined and finished")
    if ok:
        worst = lambda k: max(abs(r[k]) for r in ok)
        print(f"cross-track RMSE after joining: worst {100 * worst('cross_track_rmse_m'):.2f} cm, "
              f"max {100 * worst('cross_track_max_m'):.2f} cm; final worst {100 * worst('final_position_error_m'):.2f} cm, "
              f"{worst('final_heading_error_deg'):.3f}°; join error worst {100 * worst('join_error_m'):.2f} cm")
    for r in rows:
        if r["outcome"] != "reached":
            print(f"failed at ({r['x']:.2f}, {r['y']:.2f}, {r['phi_deg']:.0f}°): {r['reason']}")
    sys.exit(0 if len(ok) == len(rows) else 1)


if __name__ == "__main__":
    main()
