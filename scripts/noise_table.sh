#!/usr/bin/env bash
# The adaptive-noise figures of docs/results.md: rendered 30 fps flights (manoeuvres of ±35°,
# clear air), each detected once; the raw detections replayed by `horizon compare` through the
# Kalman filter with the noise it learns (the default) and with the fixed figures, and the flight
# filtered with the gyro. Three kinds of flight: sharp (no vibration), a shaky mount (camera jitter
# σ 0.5° per frame) and harsh turbulence (2° RMS, 0.7–3 Hz). No truth reaches the filters. The
# last columns: the detector's own 1σ of the raw rows (median, and how often it holds the error).
# Usage: scripts/noise_table.sh [BUILD_DIR] [SEED...]   (default seeds 601 602 603)
set -euo pipefail
H=${1:-build}/horizon
shift || true
SEEDS=("${@:-601 602 603}")
[ $# -eq 0 ] && SEEDS=(601 602 603)
W=out/noise-table
mkdir -p "$W"
declare -A KIND=([sharp]="--camera-jitter 0" [shaky]="--camera-jitter 0.5" [harsh]="--turbulence 2 --turbulence-band 0.7,3")
# var_ratio FILE: "roll_ratio pitch_ratio" of the file's own roll_deg, pitch_deg against the raw run
as_written() { sed -n 's/^as written.*roll mean [-0-9.]*° var \([-0-9.e+]*\)°², pitch mean [-0-9.]*° var \([-0-9.e+]*\)°².*/\1 \2/p' "$1"; }
echo "| flight | seed | angle | raw var (°²) | adaptive/raw | fixed/raw | adaptive adds (°) | within 1σ | within 2σ | NEES | gyro adaptive/raw | gyro fixed/raw | detector σ (°) | detector within 1σ | within 2σ |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
for kind in sharp shaky harsh; do
  for seed in "${SEEDS[@]}"; do
    d="$W/$kind-$seed"
    if [ ! -f "$d/raw.csv" ]; then
      rm -rf "$d"
      # shellcheck disable=SC2086
      "$H" simulate "$d" --flight --frames 300 --fps 30 --visibility 0 --seed "$seed" ${KIND[$kind]} > /dev/null
      # The flights fly at 50 m; the gyro log's altitude_m corrects the dip in the gyro runs, and
      # --altitude does the same here, so that every run measures the same horizon.
      "$H" detect "$d/images" --camera "$d/camera.yaml" --fps 30 -q --altitude 50 --out "$d/raw.csv"
    fi
    "$H" compare "$d/raw.csv" "$d/truth.csv" > "$d/compare.txt"
    for noise in adaptive fixed; do
      "$H" detect "$d/images" --camera "$d/camera.yaml" --fps 30 -q --filter kalman --noise "$noise" \
        --imu "$d/imu.csv" --out "$d/gyro-$noise.csv" 2> /dev/null
      "$H" compare "$d/gyro-$noise.csv" "$d/truth.csv" > "$d/compare-gyro-$noise.txt"
    done
    read -r ga_r ga_p < <(as_written "$d/compare-gyro-adaptive.txt")
    read -r gf_r gf_p < <(as_written "$d/compare-gyro-fixed.txt")
    for angle in Roll Pitch; do
      row=$(awk -v a="$angle" '/Adaptive var/ { on = 1 } on && index($0, "| " a " |") == 1 { print; exit }' "$d/compare.txt")
      hon=$(grep "^| $angle | adaptive |" "$d/compare.txt")
      det=$(grep "^| $angle | the file |" "$d/compare.txt")
      med=$(awk -F, -v c="${angle,,}_sigma_deg" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == c) k = i; next }
        $k != "" { print $k }' "$d/raw.csv" | sort -g | awk '{ v[NR] = $1 } END { printf "%.4f", v[int((NR + 1) / 2)] }')
      raw=$(echo "$row" | cut -d'|' -f3 | tr -d ' ')
      if [ "$angle" = Roll ]; then ga=$ga_r gf=$gf_r; else ga=$ga_p gf=$gf_p; fi
      echo "| $kind | $seed | ${angle,,} | $raw | $(echo "$row" | cut -d'|' -f5 | tr -d ' ') |" \
        "$(echo "$row" | cut -d'|' -f7 | tr -d ' ') | $(echo "$row" | cut -d'|' -f8 | tr -d ' ') |" \
        "$(echo "$hon" | cut -d'|' -f4 | tr -d ' ') | $(echo "$hon" | cut -d'|' -f5 | tr -d ' ') |" \
        "$(echo "$hon" | cut -d'|' -f6 | tr -d ' ') |" \
        "$(awk -v a="$ga" -v r="$raw" 'BEGIN { printf "%.3f", a / r }') |" \
        "$(awk -v a="$gf" -v r="$raw" 'BEGIN { printf "%.3f", a / r }') | $med |" \
        "$(echo "$det" | cut -d'|' -f4 | tr -d ' ') | $(echo "$det" | cut -d'|' -f5 | tr -d ' ') |"
    done
  done
done
