#!/usr/bin/env bash
# Every detection field on horizon-uav-dev, per preset, without the timing column, so that two
# builds can be compared byte for byte:
#   scripts/dev_detections.sh BUILD/horizon OUT_DIR      (then: diff -r OUT_A OUT_B)
set -euo pipefail
bin=${1:?usage: dev_detections.sh HORIZON_BINARY OUT_DIR}
out=${2:?usage: dev_detections.sh HORIZON_BINARY OUT_DIR}
data="$(dirname "$0")/../../shared/data/horizon-uav-dev"
[ -d "$data" ] || { echo "dev_detections: $data not found (needs ../shared beside the checkout)" >&2; exit 1; }
mkdir -p "$out"
run() {  # name, detect options...
  local name=$1; shift
  "$bin" detect "$data/images" --quiet --out - "$@" | cut -d, -f1-10,12- > "$out/$name.csv"
  case " $* " in *" --filter "*) return ;; esac
  # eval.json carries the per-frame metrics at full precision; drop the timing fields.
  "$bin" eval "$data" --quiet --out "$out/eval-$name" "$@" > /dev/null
  python3 -c 'import json, sys
j = json.load(open(sys.argv[1]))
for f in j["frames"]: f.pop("ms", None)
j["summary"] = {k: v for k, v in j["summary"].items() if not k.startswith("ms") and k != "reliability"}  # times; derived
json.dump(j, open(sys.argv[2], "w"), indent=1, sort_keys=True)' "$out/eval-$name/eval.json" "$out/$name.eval.json"
  rm -rf "$out/eval-$name"
}
run default
run paper --preset paper
run hsv --method hsv
run default-dehaze --dehaze
run kalman --filter kalman --fps 30
echo "dev_detections: $(wc -l < "$out/default.csv") rows per preset in $out"
