#!/usr/bin/env bash
# The README's method table: ghld and hsv, each with and without --dehaze, on the dev set and on
# rendered haze, low-light and overcast sets. Usage: scripts/method_table.sh [BUILD_DIR]
set -euo pipefail
B=${1:-build}
H="$B/horizon"
DEV=../shared/data/horizon-uav-dev
mkdir -p out/sets
"$H" simulate out/sets/haze     --frames 100 --seed 21 --visibility 1200 > /dev/null
"$H" simulate out/sets/lowlight --frames 100 --seed 22 --brightness 0.25 --noise 3 > /dev/null
"$H" simulate out/sets/overcast --frames 100 --seed 23 --overcast > /dev/null
"$H" simulate out/sets/clear    --frames 100 --seed 24 > /dev/null
echo "| set · method | pass | mean angle error | HLW AUC | median time | confident wrong |"
echo "|---|---|---|---|---|---|"
for set in dev clear haze lowlight overcast; do
  if [ "$set" = dev ]; then D=$DEV; CAM=(); [ -d "$D" ] || continue; else D=out/sets/$set; CAM=(--camera "$D/camera.yaml"); fi
  for m in ghld hsv; do
    for dh in "" "--dehaze"; do
      "$H" eval "$D" --method "$m" $dh "${CAM[@]}" -q --out "out/table/$set-$m${dh:+-dehaze}" --row "$set · $m${dh:+ + dehaze}"
    done
  done
done
echo
echo "| blue-sky frames only (≥ 25 % of the labelled sky blue by the second paper's rule) | pass | mean angle error | HLW AUC | median time | confident wrong |"
echo "|---|---|---|---|---|---|"
[ -d "$DEV" ] && "$H" eval "$DEV" --method hsv --blue-sky 0.25 -q --out out/table/dev-hsv-blue --row "dev · hsv"
"$H" eval out/sets/clear --method hsv --blue-sky 0.25 --camera out/sets/clear/camera.yaml -q --out out/table/clear-hsv-blue --row "clear · hsv"
