#!/usr/bin/env bash
# Every fifth start of the 105-start grid through rendered pictures, robust law, 10 Hz: clean,
# then with 2 gray levels of sensor noise and the views 20 % darker than the target image.
# Prints one Markdown row per start (final position and heading error, or why it stopped)
# and the issue's bounds as a last row. About 20 min on 2 cores.
# Usage: scripts/images-grid.sh [path/to/omniservo] [extra flags]
set -euo pipefail
bin=${1:-target/release/omniservo}
shift || true
extra=("$@")
run() {
  "$bin" sweep --law robust --measure images --dt 0.1 --starts grid --shard 0/5 --json \
    "${extra[@]}" "$@"
}
clean=$(mktemp)
noisy=$(mktemp)
trap 'rm -f "$clean" "$noisy"' EXIT
run > "$clean"
run --image-noise 2 --illumination 0.8 > "$noisy"
python3 - "$clean" "$noisy" <<'PY'
import json, sys
clean, noisy = (json.load(open(p))["runs"] for p in sys.argv[1:3])
def cell(r):
    c = "%.2f cm, %.4f°" % (100 * r["position_error_m"], r["heading_error_deg"])
    if r["outcome"] != "reached":
        c += " ✗ (" + (r["failure"] or r["outcome"])[:50] + ")"
    return c
def within(runs, cm, deg):
    return sum(r["outcome"] == "reached" and 100 * r["position_error_m"] <= cm
               and r["heading_error_deg"] <= deg for r in runs)
print("| start | clean | noise 2, illumination 0.8 |")
print("|---|---|---|")
for a, b in zip(clean, noisy):
    start = "(%g, %g, %g°)" % (a["start_x"], a["start_y"], a["start_phi_deg"])
    print("| %s | %s | %s |" % (start, cell(a), cell(b)))
print("| within 1 cm, 0.2° / 2 cm, 0.3° | %d of %d | %d of %d |"
      % (within(clean, 1, 0.2), len(clean), within(noisy, 2, 0.3), len(noisy)))
PY
