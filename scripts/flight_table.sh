#!/usr/bin/env bash
# The README's temporal-filter figures: a rendered 300-frame flight with turbulence, camera
# vibration and a 2 s pull-up without horizon; raw, Kalman, Gaussian, and Kalman + gyro.
set -euo pipefail
H=${1:-build}/horizon
F=out/flight
rm -rf "$F"
"$H" simulate "$F" --flight --frames 300 --fps 30 --turbulence 1.5 --camera-jitter 0.5 --gap 4 --seed 5
"$H" detect "$F/images" --fps 30 --camera "$F/camera.yaml" -q --out "$F/raw.csv"
"$H" compare "$F/raw.csv" "$F/truth.csv" --meas-sigma-roll 0.5 --meas-sigma-pitch 0.46 --plot "$F/compare.png"
"$H" detect "$F/images" --fps 30 --camera "$F/camera.yaml" --filter kalman --imu "$F/imu.csv" \
  --meas-sigma-roll 0.5 --meas-sigma-pitch 0.46 -q --out "$F/gyro.csv"
"$H" compare "$F/gyro.csv" "$F/truth.csv" --meas-sigma-roll 0.5 --meas-sigma-pitch 0.46 --plot "$F/compare-gyro.png"
# The same flight, calmer and in clear air: where the Kalman filter alone does help.
C=out/flight-calm
rm -rf "$C"
"$H" simulate "$C" --flight --frames 300 --fps 30 --turbulence 0.5 --camera-jitter 0.5 --gap 4 --seed 5 --visibility 0
"$H" detect "$C/images" --fps 30 --camera "$C/camera.yaml" -q --out "$C/raw.csv"
"$H" compare "$C/raw.csv" "$C/truth.csv" --meas-sigma-roll 0.5 --meas-sigma-pitch 0.46 --plot "$C/compare.png"
