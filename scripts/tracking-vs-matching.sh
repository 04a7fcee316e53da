#!/usr/bin/env bash
# The §5.2 comparison on a rendered sequence: the tensor estimated per frame from tracked
# features (LK) and from features matched afresh in every frame (descriptors + ratio test),
# both through MSAC; prints the frame-to-frame jitter of ξ1 and ξ2 and the time per frame.
#   scripts/tracking-vs-matching.sh [path/to/omniservo] [frames]
set -euo pipefail
bin=${1:-target/release/omniservo}
frames=${2:-41}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
# Forward along a slight curve toward the target (the last frame), 10 cm per frame.
"$bin" render --from 1,-6,20 --to 0.2,-2,10 --frames "$frames" --samples 2 --out "$dir/seq" >/dev/null
printf '%-8s %10s %10s %10s %12s %14s\n' mode frames estimated "|Δξ1|" "|Δξ2|" "ms per frame"
for mode in track match; do
  "$bin" track "$dir/seq" --centre 512,384 --features "$mode" --json --out "$dir/$mode" |
    python3 -c '
import json, sys
d = json.load(sys.stdin)
print(f"{sys.argv[1]:<8} {d[\"frames\"]:>10} {d[\"estimated_frames\"]:>10} {d[\"xi1_jitter\"]:>10.4f} {d[\"xi2_jitter\"]:>12.4f} {d[\"track_ms_per_frame\"]:>14.1f}")
' "$mode"
done
