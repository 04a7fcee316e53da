#!/usr/bin/env bash
# The §5.2 comparison on a rendered sequence: the tensor estimated per frame from tracked
# features (LK) and from features matched afresh in every frame (descriptors + ratio test),
# both through MSAC; prints the median frame-to-frame change of ξ1 and ξ2 (|Δξ|), the same with
# the steady trend of the motion removed (|Δ²ξ|: second differences), and the time per frame.
#   scripts/tracking-vs-matching.sh [path/to/omniservo] [frames]
set -euo pipefail
bin=${1:-target/release/omniservo}
frames=${2:-41}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
# Forward along a slight curve toward the target (the last frame), 10 cm per frame.
"$bin" render --from 1,-6,20 --to 0.2,-2,10 --frames "$frames" --samples 2 --out "$dir/seq" >/dev/null
printf '%-8s %8s %10s %8s %8s %10s %10s %13s\n' mode frames estimated "|Δξ1|" "|Δξ2|" "|Δ²ξ1|" "|Δ²ξ2|" "ms per frame"
for mode in track match; do
  "$bin" track "$dir/seq" --centre 512,384 --features "$mode" --json --out "$dir/$mode" |
    python3 -c '
import json, sys
d = json.load(sys.stdin)
row = (sys.argv[1], d["frames"], d["estimated_frames"], d["xi1_jitter"], d["xi2_jitter"],
       d["xi1_roughness"], d["xi2_roughness"], d["track_ms_per_frame"])
print("%-8s %8d %10d %8.4f %8.4f %10.4f %10.4f %13.1f" % row)
' "$mode"
done
