#!/usr/bin/env bash
# The accuracy table of README.md and docs/results.md: horizon eval on horizon-uav-dev (the
# default, its full-resolution path and the paper preset) and on rendered sets with exact truth
# (clear air, haze, low light, overcast; 100 frames each).
#   scripts/accuracy_table.sh [BUILD_DIR]
# Prints a Markdown table. Pass = angle error < 5° and |Δρ|/H < 5 %.
set -euo pipefail
B=${1:-build}
H="$B/horizon"
DEV="$(dirname "$0")/../../shared/data/horizon-uav-dev"
OUT=out/accuracy
mkdir -p "$OUT/sets"
"$H" simulate "$OUT/sets/clear"    --frames 100 --seed 24 > /dev/null
"$H" simulate "$OUT/sets/haze"     --frames 100 --seed 21 --visibility 1200 > /dev/null
"$H" simulate "$OUT/sets/lowlight" --frames 100 --seed 22 --brightness 0.25 --noise 3 > /dev/null
"$H" simulate "$OUT/sets/overcast" --frames 100 --seed 23 --overcast > /dev/null
row() {  # label, dataset, eval options...
  local label=$1 data=$2; shift 2
  local dir="$OUT/$(echo "$label" | tr -c 'a-z0-9' '_')"
  "$H" eval "$data" -q --out "$dir" "$@" > /dev/null
  python3 - "$label" "$dir/eval.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[2]))["summary"]
c = s["confusion"]
f = lambda v, fmt: "–" if v is None else fmt.format(v)
print(f"| {sys.argv[1]} | {f(s['pass_rate'] * 100, '{:.1f} %')} | {f(s['mean_angle_deg'], '{:.3f}°')} | "
      f"{f(s['mean_rho_px'], '{:.2f} px')} | {f(s['hlw_auc'] * 100, '{:.1f} %')} | {c['tp']} / {c['fn']} | "
      f"{s['confident_wrong']} | {f(s['ms_median'], '{:.2f} ms')} |")
PY
}
echo "| set · configuration | pass | mean angle error | mean \|Δρ\| | HLW AUC | horizon found / missed | confident wrong | median time |"
echo "|---|---|---|---|---|---|---|---|"
if [ -d "$DEV" ]; then
  row "dev · default" "$DEV"
  row "dev · default, full resolution" "$DEV" --process-max-side -1
  row "dev · paper preset" "$DEV" --preset paper
else
  echo "accuracy_table: $DEV not found; the dev rows are left out" >&2
fi
for set in clear haze lowlight overcast; do
  row "$set · default" "$OUT/sets/$set" --camera "$OUT/sets/$set/camera.yaml"
done
