#!/usr/bin/env bash
# MAVLink against node-mavlink, an independent implementation, over UDP on the loopback address:
#   tests/mavlink/run_test.sh HORIZON_CLI
# 1. `horizon detect --mavlink udpin:127.0.0.1:PORT` on a rendered 300-frame flight, with node-mavlink
#    (peer.cjs) sending the flight's gyro as HIGHRES_IMU and its altitude as GLOBAL_POSITION_INT;
# 2. node-mavlink's decoding of our ATTITUDE, ATTITUDE_QUATERNION and HEARTBEAT checked against
#    the rows we wrote;
# 3. the fused rows checked against the same gyro given as a CSV (--imu), which must differ from
#    no gyro at all.
# Exit 77 (a skip for ctest) when node or node-mavlink is missing; every process is bounded by
# `timeout`.
set -euo pipefail
H=$1
HERE=$(cd "$(dirname "$0")" && pwd)
command -v node > /dev/null || { echo "SKIP: node is not installed (Debian: nodejs)"; exit 77; }
[ -d "$HERE/node_modules/node-mavlink" ] || {
  echo "SKIP: node-mavlink is not installed (scripts/setup.sh runs npm install in tests/mavlink)"; exit 77; }
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
# A shaky mount (camera jitter 0.5°), so that the gyro visibly changes the fused rows.
"$H" simulate "$T/flt" --flight --frames 300 --camera-jitter 0.5 > /dev/null
COMMON=(detect "$T/flt/images" --fps 30 --filter kalman --camera "$T/flt/camera.yaml" -q)
"$H" "${COMMON[@]}" --imu "$T/flt/imu.csv" -o "$T/csv.csv"
"$H" "${COMMON[@]}" --altitude 50 -o "$T/nogyro.csv"
PORT=$(python3 -c 'import socket; s=socket.socket(socket.AF_INET, socket.SOCK_DGRAM); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
timeout 60 "$H" "${COMMON[@]}" --mavlink "udpin:127.0.0.1:$PORT" -o "$T/mav.csv" &
RECEIVER=$!
HEXPORT=$(printf '%04X' "$PORT")
for _ in $(seq 400); do  # until horizon has bound its port (nothing may be sent before)
  grep -q ":$HEXPORT " /proc/net/udp && break
  sleep 0.05
done
ALT=$(awk -F, 'NR == 2 { print $5 }' "$T/flt/imu.csv")
timeout 70 node "$HERE/peer.cjs" "$PORT" "$T/flt/imu.csv" "$ALT" "$T/got.json"
wait "$RECEIVER"
python3 - "$T" <<'PY'
import csv, json, math, sys
T = sys.argv[1]
rows = lambda name: list(csv.DictReader(open(f"{T}/{name}")))
mav, via_csv, nogyro = rows("mav.csv"), rows("csv.csv"), rows("nogyro.csv")
got = json.load(open(f"{T}/got.json"))
sent = [r for r in mav if r["roll_deg"]]
assert len(mav) == 300 and len(sent) == len(got["attitude"]) > 290, (len(mav), len(sent), len(got["attitude"]))
worst = 0.0
for r, a, q in zip(sent, got["attitude"], got["attitude_quaternion"]):
    for key, rad in (("roll_deg", a["roll"]), ("pitch_deg", a["pitch"])):
        worst = max(worst, abs(math.degrees(rad) - float(r[key])))
    w, x, y, z = q["q"]
    roll = math.degrees(math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y)))
    assert abs(roll - float(r["roll_deg"])) < 1e-3, (roll, r["roll_deg"])
assert worst < 1e-4, f"node-mavlink decodes our ATTITUDE {worst} deg away from the rows"
assert got["heartbeats"] >= 1 and got["compid"] == 191 and got["sysid"] == 1, got
diff = lambda a, b: max(abs(float(x[k]) - float(y[k])) for x, y in zip(a, b) for k in ("roll_deg", "pitch_deg"))
assert diff(mav, via_csv) < 1e-3, f"MAVLink gyro and CSV gyro differ by {diff(mav, via_csv)} deg"
assert diff(via_csv, nogyro) > 0.01, "the gyro made no difference: the check above would prove nothing"
print(f"mavlink: {len(sent)} ATTITUDE decoded by node-mavlink within {worst:.1e} deg of the rows; "
      f"HIGHRES_IMU fusion equals the CSV gyro's (max {diff(mav, via_csv):.1e} deg; without a gyro "
      f"{diff(via_csv, nogyro):.2f} deg away)")
PY
