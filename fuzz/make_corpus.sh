#!/usr/bin/env bash
# Regenerates the seed corpora in fuzz/corpus/<target>/ from the CLI's own outputs (renders,
# detections, camera files) and a few hand-written files: valid inputs of every form each
# reader takes, so that the fuzzers start from deep paths. Files named regress-* (inputs that
# once broke a contract) are kept. Usage: fuzz/make_corpus.sh [BUILD]
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
H=$BUILD/horizon
C=fuzz/corpus
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
# Findings the fuzzers made, kept as regress-* seeds so that they stay fixed, are not regenerated.
find "$C" -type f ! -name 'regress-*' -delete 2> /dev/null || true
mkdir -p "$C"/{fuzz_camera_yaml,fuzz_sensor_csv,fuzz_heading_batch,fuzz_time,fuzz_compare,fuzz_decode_detect,fuzz_mavlink}

# Frames, truth, an IMU log and camera files from short renders.
"$H" simulate "$TMP/flight" --flight -n 12 --width 64 --height 40 --seed 3 > /dev/null
"$H" simulate "$TMP/fish" -n 2 --width 64 --height 40 --lens fisheye --hfov 160 --seed 4 > /dev/null
"$H" simulate "$TMP/wide" -n 2 --width 64 --height 40 --lens wide --jpeg-quality 80 --seed 5 > /dev/null
"$H" simulate "$TMP/ir" -n 2 --width 64 --height 40 --thermal --surface sea --seed 6 > /dev/null
"$H" simulate "$TMP/osd" -n 2 --width 64 --height 40 --letterbox --osd --seed 7 > /dev/null
cp "$TMP/flight/camera.yaml" $C/fuzz_camera_yaml/ros_pinhole.yaml
cp "$TMP/fish/camera.yaml" $C/fuzz_camera_yaml/ros_equidistant.yaml
cp "$TMP/wide/camera.yaml" $C/fuzz_camera_yaml/ros_plumb_bob.yaml
cat > $C/fuzz_camera_yaml/kalibr_radtan.yaml <<'YAML'
cam0:
  camera_model: pinhole
  intrinsics: [1290.0, 1291.0, 959.5, 599.5]
  distortion_model: radtan
  distortion_coeffs: [-0.05, 0.01, 0.0, 0.0]
  resolution: [1920, 1200]
  T_cam_imu:
  - [0.0, 1.0, 0.0, 0.01]
  - [0.0, 0.0, 1.0, 0.0]
  - [1.0, 0.0, 0.0, 0.02]
  - [0.0, 0.0, 0.0, 1.0]
YAML
cat > $C/fuzz_camera_yaml/kalibr_equidistant.yaml <<'YAML'
cam0:
  camera_model: pinhole
  intrinsics: [300.0, 300.0, 319.5, 239.5]
  distortion_model: equidistant
  distortion_coeffs: [0.01, -0.002, 0.0, 0.0]
  resolution: [640, 480]
YAML
cat > $C/fuzz_camera_yaml/ros_rational.yaml <<'YAML'
image_width: 640
image_height: 480
camera_matrix: {rows: 3, cols: 3, data: [417.5, 0, 327.9, 0, 417.5, 214.3, 0, 0, 1]}
distortion_model: rational_polynomial
distortion_coefficients: {rows: 1, cols: 8, data: [-0.1, 0.02, 0.001, -0.002, 0, 0, 0, 0]}
YAML

head -40 "$TMP/flight/imu.csv" > $C/fuzz_sensor_csv/imu.csv
printf 't_s,altitude_m\n0,50\n0.5,51.5\n1,53\n' > $C/fuzz_sensor_csv/telemetry.csv
printf '\xef\xbb\xbft_s , gx_rad_s , gy_rad_s , gz_rad_s\n0,0.01,0,0\n0.005,0.02,0.001,0\n' > $C/fuzz_sensor_csv/bom_spaces.csv

printf '2026-06-21T10:00:00Z' > $C/fuzz_time/zulu
printf '2026-06-21T10:00:00.250+02:00' > $C/fuzz_time/offset
printf '1999-12-31T23:59:60Z' > $C/fuzz_time/leap
printf '2024-02-29T00:00:00-14:00' > $C/fuzz_time/leap_day

# Heading batches over the rendered sky the target writes beside them (sky.png, i0..i135.png).
printf 'mosaic,time_utc,lat_deg,lon_deg,roll_deg,pitch_deg\nsky.png,2026-06-21T10:00:00Z,45,5,5,-3\n' \
  > $C/fuzz_heading_batch/mosaic.csv
printf 'i0,i45,i90,i135,time_utc,lat_deg,lon_deg,roll_deg,pitch_deg\ni0.png,i45.png,i90.png,i135.png,2026-03-20T14:30:00+01:00,-33.9,18.4,0,0\n' \
  > $C/fuzz_heading_batch/four.csv

# compare: a detect output, a NUL, then the truth; raw and filtered.
"$H" detect "$TMP/flight/images" --out "$TMP/raw.csv" --fps 30 > /dev/null 2>&1 || true
"$H" detect "$TMP/flight/images" --out "$TMP/kal.csv" --fps 30 --filter kalman > /dev/null 2>&1 || true
{ cat "$TMP/raw.csv"; printf '\0'; cat "$TMP/flight/truth.csv"; } > $C/fuzz_compare/raw_truth
{ cat "$TMP/kal.csv"; printf '\0'; cat "$TMP/flight/truth.csv"; } > $C/fuzz_compare/kalman_truth

# Frames: PNG, JPEG, 16-bit thermal PNG, letterbox with OSD, a fisheye, and a JPEG cut short.
cp "$TMP/flight/images/$(ls "$TMP/flight/images" | head -1)" $C/fuzz_decode_detect/flight.png
cp "$TMP/wide/images/$(ls "$TMP/wide/images" | head -1)" $C/fuzz_decode_detect/wide.jpg
cp "$TMP/ir/images/$(ls "$TMP/ir/images" | head -1)" $C/fuzz_decode_detect/thermal16.png
cp "$TMP/osd/images/$(ls "$TMP/osd/images" | head -1)" $C/fuzz_decode_detect/osd.png
cp "$TMP/fish/images/$(ls "$TMP/fish/images" | head -1)" $C/fuzz_decode_detect/fisheye.png
# The other formats the frame source reads (read_image_header), converted by FFmpeg.
F=$C/fuzz_decode_detect/flight.png
for e in bmp tif webp ppm jp2; do ffmpeg -loglevel error -y -i "$F" "$C/fuzz_decode_detect/flight.$e"; done
ffmpeg -loglevel error -y -i "$F" -compression zip16 -format half "$C/fuzz_decode_detect/flight.exr"
J=$C/fuzz_decode_detect/wide.jpg
head -c $(( $(stat -c %s "$J") / 2 )) "$J" > $C/fuzz_decode_detect/cut.jpg

# MAVLink v2 frames (X.25 CRC with each message's CRC_EXTRA), back to back and split.
python3 - "$C/fuzz_mavlink" <<'PY'
import struct, sys
def crc(data, extra):
    c = 0xFFFF
    for b in data + bytes([extra]):
        t = b ^ (c & 0xFF); t = (t ^ (t << 4)) & 0xFF
        c = ((c >> 8) ^ (t << 8) ^ (t << 3) ^ (t >> 4)) & 0xFFFF
    return c
def frame(seq, msgid, payload, extra):
    payload = payload.rstrip(b'\0') or b'\0'
    head = struct.pack('<BBBBBB', len(payload), 0, 0, seq, 1, 191) + struct.pack('<I', msgid)[:3]
    return b'\xfd' + head + payload + struct.pack('<H', crc(head + payload, extra))
hb = frame(0, 0, struct.pack('<IBBBBB', 0, 18, 8, 0, 4, 3), 50)
att = frame(1, 30, struct.pack('<I6f', 1000, 0.1, -0.05, 1.2, 0.01, 0.0, -0.02), 39)
ts = frame(2, 111, struct.pack('<qq', 0, 123456789), 34)
out = sys.argv[1]
open(out + '/heartbeat', 'wb').write(hb)
open(out + '/attitude', 'wb').write(att)
open(out + '/stream', 'wb').write(b'garbage' + hb + att + ts + att[:7])
PY
for d in $C/*/; do echo "$(basename "$d"): $(ls "$d" | wc -l) files, $(du -sk "$d" | cut -f1) KiB"; done
