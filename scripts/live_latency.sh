#!/usr/bin/env bash
# Latency of a live stream under --realtime: a rendered 480x300 flight sent at 30 fps over UDP on
# the loopback address (ffmpeg, lossless H.264 RGB in MPEG-TS), received by `horizon detect`.
#   scripts/live_latency.sh [BUILD_DIR] [FRAMES]
# Prints the rows received, the frames dropped and the median and 90th percentile of latency_ms
# (from a frame's decoding to its row being written).
set -euo pipefail
B=${1:-build}
N=${2:-300}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
"$B/horizon" simulate "$T/flt" --flight --frames "$N" > /dev/null
PORT=$(python3 -c 'import socket; s=socket.socket(socket.AF_INET, socket.SOCK_DGRAM); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
URL="udp://127.0.0.1:$PORT"
timeout 120 "$B/horizon" detect "$URL?timeout=2000000" --realtime --camera "$T/flt/camera.yaml" -q -o "$T/rows.csv" &
RECEIVER=$!
HEXPORT=$(printf '%04X' "$PORT")
for _ in $(seq 200); do  # until the receiver has bound its port
  grep -q ":$HEXPORT " /proc/net/udp && break
  sleep 0.05
done
timeout 120 ffmpeg -loglevel error -re -framerate 30 -i "$T/flt/images/frame_%06d.png" \
  -c:v libx264rgb -qp 0 -g 1 -preset ultrafast -tune zerolatency -f mpegts "$URL?pkt_size=1316"
wait "$RECEIVER" || true
python3 - "$T/rows.csv" "$N" <<'PY'
import csv, statistics, sys
rows = list(csv.DictReader(open(sys.argv[1])))
lat = sorted(float(r["latency_ms"]) for r in rows if r["latency_ms"])
n = int(sys.argv[2])
print(f"rows {len(rows)} of {n} frames sent ({n - len(rows)} dropped or lost); latency_ms median "
      f"{statistics.median(lat):.2f}, p90 {lat[int(0.9 * (len(lat) - 1))]:.2f}, max {lat[-1]:.2f}")
PY
