#!/usr/bin/env bash
# The wild-footage stress sets (issues "In the wild I" and "II"), rendered with exact truth by `horizon
# simulate`, and how the default detector does on each (100 frames, 480×300 sensor, seeds that
# nothing was tuned on):
#   scripts/stress_table.sh [BUILD_DIR] [FRAMES]
#   ROWS='thin sky|flight' scripts/stress_table.sh   # only the rows whose label matches (grep -E)
# Prints a Markdown table. Abstained = frames reported with has_horizon = 0. Roll RMSE is against
# the renderer's attitude, over the lines reported (has_horizon = 1) and over every line found
# (candidates too), on frames with a true horizon. On a skyline (trees, buildings, hills,
# rendered from 2 m up) the line lies on its floor, and along the straight stretch where the
# horizon shows between the clutter if there is one; where the clutter hides the horizon all
# along, pitch is biased by its height, and the line fails the pass test (which compares with
# the true horizon) when that exceeds 5 % of the frame.
set -euo pipefail
B=${1:-build}
N=${2:-100}
H="$B/horizon"
OUT=out/stress
mkdir -p "$OUT"
set_row() {  # label, seed, simulate options...
  local label=$1 seed=$2; shift 2
  if [ -n "${ROWS:-}" ] && ! grep -qE -- "$ROWS" <<< "$label"; then return 0; fi
  local dir="$OUT/$(echo "$label" | tr -c 'a-z0-9' '_')"
  rm -rf "$dir"
  "$H" simulate "$dir" --frames "$N" --seed "$seed" "$@" > /dev/null
  "$H" eval "$dir" --camera "$dir/camera.yaml" -q --out "$dir/eval" > /dev/null
  python3 - "$label" "$dir/eval/eval.json" "$dir/truth.csv" <<'PY'
import csv, json, sys
j = json.load(open(sys.argv[2]))
s, c = j["summary"], j["summary"]["confusion"]
n = s["frames"]
f = lambda v, fmt: "–" if v is None else fmt.format(v)
abstained = c["fn"] + c["tn"]
truth = {r["filename"]: float(r["roll_deg"]) for r in csv.DictReader(open(sys.argv[3])) if r["has_horizon"] == "1"}
def roll_rmse(keep):
    e = [((f["roll_deg"] - truth[f["filename"]] + 180) % 360 - 180) ** 2 for f in j["frames"]
         if f["roll_deg"] is not None and f["filename"] in truth and keep(f)]
    return f((sum(e) / len(e)) ** 0.5 if e else None, '{:.2f}°')
roll = roll_rmse(lambda fr: fr["predicted_has"]) + " / " + roll_rmse(lambda fr: True)
print(f"| {sys.argv[1]} | {f(None if c['tp'] + c['fn'] == 0 else s['pass_rate'] * 100, '{:.1f} %')} | "
      f"{f(s['mean_angle_deg'], '{:.3f}°')} | {roll} | "
      f"{s['confident_wrong']} | {abstained} / {n} | "
      f"{f(s['reliability']['aurc'], '{:.3f}')} | {f(s['ms_median'], '{:.2f} ms')} |")
PY
}
echo "| set | pass | mean angle error | roll RMSE (reported / every line) | confident wrong | abstained | AURC | median time |"
echo "|---|---|---|---|---|---|---|---|"
set_row "random views (reference)" 30
set_row "OSD + letterbox, JPEG 75" 31 --osd --letterbox --jpeg-quality 75
set_row "OSD + letterbox, a flight (one layout)" 56 --flight --osd --letterbox
set_row "thin sky (2–10 %)" 32 --thin-sky
set_row "no horizon (ground / sky only)" 33 --no-horizon
set_row "JPEG 40" 34 --jpeg-quality 40
set_row "motion blur 6 px" 35 --motion-blur 6
set_row "skyline: trees" 36 --skyline trees
set_row "skyline: buildings" 37 --skyline buildings
set_row "skyline: hills" 38 --skyline hills
set_row "thermal (LWIR), land" 39 --thermal
set_row "thermal (LWIR), sea" 40 --thermal --surface sea
set_row "thermal (LWIR), OSD" 48 --thermal --osd
set_row "thermal (LWIR), overcast" 51 --thermal --overcast
set_row "thermal (LWIR), no horizon" 52 --thermal --no-horizon
set_row "thermal (LWIR), 40° lens" 53 --thermal --hfov 40
set_row "thermal (LWIR), thin sky" 55 --thermal --thin-sky
set_row "sea, clear air" 49 --surface sea
set_row "sea, overcast, thin sky" 50 --surface sea --overcast --thin-sky
set_row "sun in view (glare, flare)" 41 --sun-in-view
set_row "sun in view, thin sky" 58 --sun-in-view --thin-sky
set_row "dusk, haze (3 km visibility)" 42 --dusk --visibility 3000
set_row "thin sky, dusk haze (4 km)" 57 --thin-sky --dusk --visibility 4000
set_row "wide lens 95°: thin sky, bars" 45 --lens wide --hfov 95 --thin-sky --letterbox
set_row "fisheye 140°: OSD, bars, JPEG 60" 46 --lens fisheye --hfov 140 --osd --letterbox --jpeg-quality 60
set_row "fisheye 140°: thin sky, OSD" 54 --lens fisheye --hfov 140 --thin-sky --osd
set_row "fisheye 140°: no horizon, OSD" 47 --lens fisheye --hfov 140 --no-horizon --osd
