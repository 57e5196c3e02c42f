#!/usr/bin/env bash
# The README's plot of the Kalman filter with the noise it learns (the default) against the fixed
# figures: the error of each over a sharp and a shaky rendered flight (seed 604, which
# scripts/noise_table.sh does not use), with the adaptive filter's 2σ band. No truth reaches the
# filters. Usage: scripts/noise_plot.sh [BUILD_DIR] [OUT.png]
set -euo pipefail
H=${1:-build}/horizon
OUT=${2:-docs/img/noise-adaptive-vs-fixed.png}
W=out/noise-plot
declare -A KIND=([sharp]="--camera-jitter 0" [shaky]="--camera-jitter 0.5")
for kind in sharp shaky; do
  d="$W/$kind"
  if [ ! -f "$d/truth.csv" ]; then
    rm -rf "$d"
    # shellcheck disable=SC2086
    "$H" simulate "$d" --flight --frames 300 --fps 30 --visibility 0 --seed 604 ${KIND[$kind]} > /dev/null
  fi
  for noise in adaptive fixed; do
    "$H" detect "$d/images" --camera "$d/camera.yaml" --fps 30 -q --altitude 50 --filter kalman --noise "$noise" \
      --out "$d/$noise.csv"
  done
done
mkdir -p "$(dirname "$OUT")"
/usr/bin/python3 "$(dirname "$0")/plot_noise.py" "$W/sharp" "$W/shaky" --out "$OUT"
echo "wrote $OUT"
