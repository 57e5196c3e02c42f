#!/usr/bin/env bash
# The wild-footage stress sets (issue "In the wild I"), rendered with exact truth by `horizon
# simulate`, and how the default detector does on each (100 frames, 480×300 sensor, seeds that
# nothing was tuned on):
#   scripts/stress_table.sh [BUILD_DIR] [FRAMES]
# Prints a Markdown table. Abstained = frames reported with has_horizon = 0.
set -euo pipefail
B=${1:-build}
N=${2:-100}
H="$B/horizon"
OUT=out/stress
mkdir -p "$OUT"
set_row() {  # label, seed, simulate options...
  local label=$1 seed=$2; shift 2
  local dir="$OUT/$(echo "$label" | tr -c 'a-z0-9' '_')"
  rm -rf "$dir"
  "$H" simulate "$dir" --frames "$N" --seed "$seed" "$@" > /dev/null
  "$H" eval "$dir" --camera "$dir/camera.yaml" -q --out "$dir/eval" > /dev/null
  python3 - "$label" "$dir/eval/eval.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[2]))
s, c = j["summary"], j["summary"]["confusion"]
n = s["frames"]
f = lambda v, fmt: "–" if v is None else fmt.format(v)
abstained = c["fn"] + c["tn"]
print(f"| {sys.argv[1]} | {f(None if c['tp'] + c['fn'] == 0 else s['pass_rate'] * 100, '{:.1f} %')} | "
      f"{f(s['mean_angle_deg'], '{:.3f}°')} | {s['confident_wrong']} | {abstained} / {n} | "
      f"{f(s['reliability']['aurc'], '{:.3f}')} | {f(s['ms_median'], '{:.2f} ms')} |")
PY
}
echo "| set | pass | mean angle error | confident wrong | abstained | AURC | median time |"
echo "|---|---|---|---|---|---|---|"
set_row "random views (reference)" 30
set_row "OSD + letterbox, JPEG 75" 31 --osd --letterbox --jpeg-quality 75
set_row "thin sky (2–10 %)" 32 --thin-sky
set_row "no horizon (ground / sky only)" 33 --no-horizon
set_row "JPEG 40" 34 --jpeg-quality 40
