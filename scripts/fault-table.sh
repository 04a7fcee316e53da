#!/usr/bin/env bash
# Each measurement fault alone on the four Table 1 starts (φ1 known, no image noise):
# final position error (cm) and heading error (°) per start, as a Markdown table.
# Usage: scripts/fault-table.sh [path/to/omniservo] [extra flags, e.g. --law robust]
set -euo pipefail
bin=${1:-target/release/omniservo}
shift || true
extra=("$@")
faults=(
  "none|"
  "10 Hz control|--dt 0.1"
  "100 ms latency|--latency 0.1"
  "20 % dropped frames|--dropped-frames 0.2"
  "20 % of features missing per frame|--dropout 0.2"
  "saturation 0.3 m/s, 0.5 rad/s|--v-max 0.3 --omega-max 0.5"
  "φ1 off by 30°|--phi1-error 30"
  "centre off by 5 px|--centre-error 5,0"
  "ξ off by 10 %|--xi-error 0.1"
  "30 % outliers added (msac)|--outliers 0.3 --estimator msac"
  "30 % of features mismatched (msac)|--mismatches 0.3 --estimator msac"
)
echo "| fault | (5, −5, 45°) | (−5, −12, −30°) | (0, −8, 0°) | (1, −14, −6°) |"
echo "|---|---|---|---|---|"
for f in "${faults[@]}"; do
  name=${f%%|*}
  flags=${f#*|}
  # shellcheck disable=SC2086
  "$bin" sweep --json $flags "${extra[@]}" | python3 -c '
import json, sys
name = sys.argv[1]
runs = json.load(sys.stdin)["runs"]
cells = []
for r in runs:
    cell = "%.2f cm, %.2f°" % (100 * r["position_error_m"], r["heading_error_deg"])
    if r["outcome"] != "reached":
        cell += " ✗" + (" (" + r["failure"][:40] + ")" if r["failure"] else "")
    cells.append(cell)
print("| " + name + " | " + " | ".join(cells) + " |")
' "$name"
done
