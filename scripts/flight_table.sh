#!/usr/bin/env bash
# The temporal-filter figures with fixed noise (--noise fixed). Rendered 300-frame flights (30 fps,
# 480×300) with turbulence, camera vibration and a 2 s pull-up without horizon; raw, Kalman,
# Gaussian, and Kalman + gyro. The filter's noise figures are chosen on one flight (seed 6) and
# reported on others (seeds 5, 7, 8): `horizon compare` prints the measurement σ, the process
# noise and the prior σ of the initial acceleration. scripts/noise_table.sh has the default,
# the noise learned from the flight.
# Usage: scripts/flight_table.sh [BUILD_DIR]
set -euo pipefail
H=${1:-build}/horizon
# Airframe-filtered turbulence (0.2–1.2 Hz), clear air.
FLIGHT=(--flight --frames 300 --fps 30 --turbulence 1.5 --turbulence-band 0.2,1.2 --camera-jitter 0.5 --gap 4 --visibility 0)
render() {  # render DIR SEED [extra simulate options]: frames, truth, gyro log and raw detections
  local d=$1 seed=$2; shift 2
  rm -rf "$d"
  "$H" simulate "$d" "${FLIGHT[@]}" --seed "$seed" "$@" > /dev/null
  "$H" detect "$d/images" --fps 30 --camera "$d/camera.yaml" -q --out "$d/raw.csv"
}
# 1. Choose: the measurement σ and the process noise of the Kalman filter, on seed 6.
render out/flight-select 6
"$H" compare out/flight-select/raw.csv out/flight-select/truth.csv --plot out/flight-select/compare.png | tee out/flight-select/compare.txt
read -r SR SP < <(sed -n 's/^raw error sigma: roll \([0-9.]*\)°, pitch \([0-9.]*\)°.*/\1 \2/p' out/flight-select/compare.txt)
read -r QR QP < <(sed -n 's/.*--jerk-psd-roll \([0-9.e+]*\) --jerk-psd-pitch \([0-9.e+]*\).*/\1 \2/p' out/flight-select/compare.txt)
read -r AR AP < <(sed -n 's/.*--init-accel-sigma-roll \([0-9.e+]*\) --init-accel-sigma-pitch \([0-9.e+]*\).*/\1 \2/p' out/flight-select/compare.txt)
KAL=(--noise fixed --meas-sigma-roll "$SR" --meas-sigma-pitch "$SP" --jerk-psd-roll "$QR" --jerk-psd-pitch "$QP"
     --init-accel-sigma-roll "$AR" --init-accel-sigma-pitch "$AP")
echo "chosen on seed 6: ${KAL[*]}"
# 2. Report on other flights: raw, Kalman and Gaussian, then Kalman + gyro.
for seed in 5 7 8; do
  F=out/flight-$seed
  render "$F" "$seed"
  echo "== flight seed $seed"
  "$H" compare "$F/raw.csv" "$F/truth.csv" "${KAL[@]}" --plot "$F/compare.png"
  "$H" detect "$F/images" --fps 30 --camera "$F/camera.yaml" --filter kalman "${KAL[@]}" -q --out "$F/kalman.csv"
  "$H" compare "$F/kalman.csv" "$F/truth.csv" "${KAL[@]}" --plot "$F/compare-kalman.png" | grep '^as written'
  "$H" detect "$F/images" --fps 30 --camera "$F/camera.yaml" --filter kalman --imu "$F/imu.csv" "${KAL[@]}" -q --out "$F/gyro.csv"
  "$H" compare "$F/gyro.csv" "$F/truth.csv" "${KAL[@]}" --plot "$F/compare-gyro.png" | grep '^as written'
done
# 3. The harsh case: turbulence up to 3 Hz and haze at 15 km (the visible edge lies below the
# true horizon there, a bias no filter removes).
F=out/flight-harsh
rm -rf "$F"
"$H" simulate "$F" --flight --frames 300 --fps 30 --turbulence 1.5 --camera-jitter 0.5 --gap 4 --seed 5 > /dev/null
"$H" detect "$F/images" --fps 30 --camera "$F/camera.yaml" -q --out "$F/raw.csv"
echo "== harsh flight (0.7–3 Hz turbulence, haze 15 km), seed 5"
"$H" compare "$F/raw.csv" "$F/truth.csv" "${KAL[@]}" --plot "$F/compare.png"
"$H" detect "$F/images" --fps 30 --camera "$F/camera.yaml" --filter kalman --imu "$F/imu.csv" "${KAL[@]}" -q --out "$F/gyro.csv"
"$H" compare "$F/gyro.csv" "$F/truth.csv" "${KAL[@]}" --plot "$F/compare-gyro.png" | grep '^as written'
