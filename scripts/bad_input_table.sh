#!/usr/bin/env bash
# docs/bad-input.md, its text and its table: each case of the hardening audit and each finding of
# the fuzzers (fuzz/) run against the command line, with the exit status and what the tool says
# (the first line of stderr, or a check of its output).
#   scripts/bad_input_table.sh [BUILD_DIR] > docs/bad-input.md
# Every case must end in one of: a clear error naming the input and the reason, an abstention
# with a reason, or a correct result. The script exits 1 if a case's status is not the expected
# one. Each case is also a test in tests/ (named in the last column).
set -uo pipefail
B=$(cd "${1:-build}" && pwd)
H="$B/horizon"
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
cd "$W"

# Fixtures: rendered frames, a video made by the tool itself, and damaged copies.
"$H" simulate sim --frames 30 --seed 3 > /dev/null
"$H" simulate jpg --frames 1 --jpeg-quality 90 > /dev/null
"$H" simulate fl --flight --frames 30 --seed 3 > /dev/null
"$H" detect sim/images -q --out /dev/null --fps 30 --overlay clip.avi
size=$(stat -c %s clip.avi)
head -c $((size / 2)) clip.avi > cut.avi
cp clip.avi zeroed.avi
dd if=/dev/zero of=zeroed.avi bs=1 seek=$((size * 4 / 10)) count=$((size / 5)) conv=notrunc status=none
printf 'garbage' > garbage.png
j=$(stat -c %s jpg/images/frame_000000.jpg)
head -c $((j / 2)) jpg/images/frame_000000.jpg > cut.jpg
mkfifo fifo.png
python3 -c "import zlib,struct
def chunk(t, d): return struct.pack('>I', len(d)) + t + d + struct.pack('>I', zlib.crc32(t + d))
raw = b'\x00\x80\x96\xc8'
open('one.png', 'wb').write(b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', struct.pack('>IIBBBBB', 1, 1, 8, 2, 0, 0, 0))
                            + chunk(b'IDAT', zlib.compress(raw)) + chunk(b'IEND', b''))"
cam() { printf 'image_width: 480\nimage_height: 300\ncamera_matrix:\n  data: [%s]\n' "$1" > "$2"; }
cam "1e300, 0, 240, 0, 1e300, 150, 0, 0, 1" fx_huge.yaml
cam "322, 0, 1e9, 0, 322, 150, 0, 0, 1" cx_far.yaml
printf 'cam0:\n  camera_model: pinhole\n  intrinsics: [322, 322, 240, 150]\n  resolution: [1, 1e10]\n' > kalibr_huge.yaml
{ printf '\xef\xbb\xbft_s , gx_rad_s, gy_rad_s ,gz_rad_s\n'; tail -n +2 fl/imu.csv | sed 's/,/ , /'; } > imu_bom.csv
printf 't_s,gx_rad_s,gy_rad_s,gz_rad_s\n0,0.204xyz,0,0\n' > imu_xyz.csv
printf 't_s,gx_rad_s,gy_rad_s,gz_rad_s\n0,1e300,0,0\n' > imu_huge.csv
printf 't_s,gx_rad_s,gy_rad_s,gz_rad_s\n1765000000000000000,0,0,0\n' > imu_ns.csv
awk -F, 'NR == 1 { print; next } { $1 = $1 + 20; print }' OFS=, fl/imu.csv > imu_late.csv
printf 'mosaic,time_utc,lat_deg,lon_deg\nm.png,2026-06-21T10:00:00Z,48,11\n' > level.csv
printf 'frame,t_s,roll_deg,pitch_deg\n0,0.2,1,1\n1,0.1,1,1\n' > back.csv
# Found by the fuzzers (fuzz/): coefficients without their model, a lens that folds the frame,
# a gyro log in deg/s, a prediction that is no attitude.
cam "322, 0, 240, 0, 322, 150, 0, 0, 1" unnamed.yaml && printf 'distortion_coefficients:\n  data: [0.01, 0, 0, 0]\n' >> unnamed.yaml
cam "322, 0, 240, 0, 322, 150, 0, 0, 1" fold.yaml && printf 'distortion_model: plumb_bob\ndistortion_coefficients:\n  data: [0, 0, 0, 4, 0]\n' >> fold.yaml
printf 't_s,gx_rad_s,gy_rad_s,gz_rad_s\n0,0,0,0\n0.005,0,40,0\n' > imu_deg.csv
printf 'frame,t_s,roll_deg,pitch_deg\n0,0,1,1\n1,0.033,1,95\n' > pitch95.csv
# A DICOM file named .png (GDCM, a decoder of another format, aborted on it) and a BMP whose
# header claims 40000 × 40000 pixels in 30 bytes.
{ head -c 128 /dev/zero; printf 'DICM'; head -c 64 /dev/zero; } > scan.png
{ printf 'BM'; head -c 12 /dev/zero; printf '\x28\0\0\0\x40\x9c\0\0\x40\x9c\0\0'; } > huge.bmp
printf 'x' > a_file
mkdir -p names odd
cp sim/images/frame_000000.png "names/new
line.png"
cp sim/images/frame_000000.png "$(printf 'odd/latin1_\xe9.png')"
mkdir -p other && cp sim/images/frame_00000[01].png other/

failures=0
# case LABEL EXPECTED_STATUS TEST_NAME CHECK -- COMMAND...: CHECK is a shell snippet run on out.txt,
# err.txt and the status (empty: the first line of stderr is shown).
row() {
  local label=$1 want=$2 test=$3 check=$4
  shift 5
  "$@" > out.txt 2> err.txt
  local got=$?
  local said
  if [ -n "$check" ]; then said=$(eval "$check" 2>&1); else said=$(grep -v '^\[' err.txt | head -1); fi
  said=${said//$W\//}
  said=${said//$B\//}
  said=${said//|/\\|}
  local shown=${*//$W\//}
  shown=${shown//$B\//}
  [ "$got" = "$want" ] || { failures=$((failures + 1)); said="**expected exit $want** · $said"; }
  printf '| %s | `%s` | %s | %s | %s |\n' "$label" "${shown:0:90}" "$got" "${said:0:160}" "$test"
}
rows_and_errors='echo "$(($(wc -l < out.txt) - 1)) rows, $(grep -c "cannot be decoded" out.txt) error rows"'

gyro_rows='python3 -c "import csv; r = list(csv.DictReader(open(\"k.csv\"))); print(sum(x[\"gyro\"] == \"1\" for x in r), \"of\", len(r), \"rows carried by the gyro;\", open(\"err.txt\").readline().strip()[:90])"'
cat <<'HEAD'
# Bad input: what the tool does with it

Each row is one case from the hardening audit (issue "Hardening: no crash, no silent loss, no
confident nonsense") or one finding of the fuzzers ([fuzzing.md](fuzzing.md)), run against the
command line by `scripts/bad_input_table.sh`, which generates this page
(`scripts/bad_input_table.sh build > docs/bad-input.md`) and exits 1 when a case's exit status
is not the expected one; CI runs it. Every case ends in a clear error naming
the input and the reason, an abstention or error row with a reason, or a correct result. The
last column names the test in `tests/` that asserts the same behaviour.

Exit statuses: 0 every frame read, 1 some frames or inputs could not be read (each an error row),
2 a bad command line, option value, input file or an output that cannot be written, 130/143
stopped by SIGINT/SIGTERM after a whole row.

HEAD
echo "| case | command | exit | what it says or writes | test |"
echo "|---|---|---|---|---|"
row "missing input" 1 Cli.ABadFrameIsReportedAndTheBatchGoesOn "" -- "$H" detect nope.png -q
row "not an image" 1 Cli.ABadFrameIsReportedAndTheBatchGoesOn "" -- "$H" detect garbage.png -q
row "JPEG cut at 50 %" 0 Cli.ATruncatedJpegGetsAWarningOnItsRow "grep -o 'the JPEG is cut short[^,]*' out.txt" -- "$H" detect cut.jpg -q
row "FIFO named .png" 1 Cli.AFifoNamedAsAnImageIsRefusedWithoutWaiting "" -- timeout 20 "$H" detect fifo.png -q
row "video cut at 50 %" 1 FrameSource.ADamagedVideoLosesOnlyTheFramesItCannotDecode "$rows_and_errors" -- "$H" detect cut.avi -q
row "video, 20 % zeroed mid-file" 1 FrameSource.ADamagedVideoLosesOnlyTheFramesItCannotDecode "$rows_and_errors" -- "$H" detect zeroed.avi -q
row "full disk" 2 Cli.AFullDiskIsAnErrorNotASilentLoss "" -- "$H" detect sim/images -q --out /dev/full
row "unknown output extension" 2 Cli.ExitStatusesVersionAndOutputFormats "" -- "$H" detect sim/images -q --out rows.txt
row "unwritable overlay folder" 2 Cli.BadOptionValuesAndOutputsAreNamed "" -- "$H" detect sim/images -q --overlay a_file/sub
row "same frame names, two inputs" 0 Cli.BadOptionValuesAndOutputsAreNamed "ls ov | wc -l | sed 's/$/ overlays for 32 frames/'" -- "$H" detect sim/images other -q --out /dev/null --overlay ov
row "SIGTERM mid-batch" 143 Cli.ASignalMidBatchLeavesOnlyWholeRows "python3 -c \"import csv; r = list(csv.reader(open('sig.csv'))); print(len(r) - 1, 'rows, all', len(r[0]), 'columns:', all(len(x) == len(r[0]) for x in r))\"" -- timeout --preserve-status -s TERM 1 "$H" detect $(printf 'sim/images %.0s' $(seq 200)) --threads 1 -q --out sig.csv
row "--threads 100000" 0 Cli.ThreadsAreCappedAtTheCores "" -- "$H" detect sim/images --threads 100000 --out /dev/null
row "image over --max-pixels" 1 Cli.ImagesOverMaxPixelsAreRefusedBeforeDecoding "" -- "$H" detect sim/images/frame_000000.png --max-pixels 1000 -q
row "BMP header claiming 40000 × 40000" 1 BadInput.EveryFormatsSizeIsReadFromItsHeaderBeforeDecoding "" -- "$H" detect huge.bmp -q
row "DICOM bytes named .png" 1 BadInput.EveryFormatsSizeIsReadFromItsHeaderBeforeDecoding "" -- "$H" detect scan.png -q
row "enhance on a 1×1 image" 0 Cli.EnhanceOnAOnePixelImage "tail -1 out.txt | cut -d, -f1-3" -- "$H" enhance one.png --out enh
row "camera fx = 1e300" 2 Camera.BadFilesAndValuesAreClearErrors "" -- "$H" detect sim/images -q --camera fx_huge.yaml
row "camera cx = 1e9" 2 Camera.BadFilesAndValuesAreClearErrors "" -- "$H" detect sim/images -q --camera cx_far.yaml
row "Kalibr resolution [1, 1e10]" 2 Camera.BadFilesAndValuesAreClearErrors "" -- "$H" detect sim/images -q --camera kalibr_huge.yaml
row "UTC offset +133333333" 2 Sun.BadTimesAndPlaces "" -- "$H" sun --time 0-4-1T6:8:1+133333333 --lat 45 --lon 7
row "UTC offset +99:99" 2 Sun.BadTimesAndPlaces "" -- "$H" sun --time 2026-06-21T10:00:00+99:99 --lat 45 --lon 7
row "2026-02-31" 2 Sun.BadTimesAndPlaces "" -- "$H" sun --time 2026-02-31T10:00:00Z --lat 45 --lon 7
row "--meas-sigma-roll inf" 2 Tracker.ImplausibleGyroRatesAndFilterSettingsAreRefused "" -- "$H" detect sim/images -q --fps 30 --filter kalman --meas-sigma-roll inf
row "--jerk-psd-pitch 1e308" 2 Tracker.ImplausibleGyroRatesAndFilterSettingsAreRefused "" -- "$H" detect sim/images -q --fps 30 --filter kalman --jerk-psd-pitch 1e308
row "--fps -30" 2 Cli.BadOptionValuesAndOutputsAreNamed "" -- "$H" detect sim/images -q --fps -30
row "IMU header after a BOM, spaces" 0 Tracker.ImuCsvErrorsNameTheFile "$gyro_rows" -- "$H" detect fl/images -q --fps 30 --out k.csv --camera fl/camera.yaml --filter kalman --imu imu_bom.csv
row "IMU cell 0.204xyz" 2 Tracker.ImuCsvErrorsNameTheFile "" -- "$H" detect sim/images -q --fps 30 --filter kalman --imu imu_xyz.csv
row "gyro rate 1e300" 2 Tracker.ImplausibleGyroRatesAndFilterSettingsAreRefused "" -- "$H" detect sim/images -q --fps 30 --filter kalman --imu imu_huge.csv
row "IMU times in ns" 2 Tracker.ImuCsvErrorsNameTheFile "" -- "$H" detect sim/images -q --fps 30 --filter kalman --imu imu_ns.csv
row "IMU log 20 s late" 0 Tracker.AGyroDropoutOrALogOffsetInTimeFallsBackToTheCamera "$gyro_rows" -- "$H" detect fl/images -q --fps 30 --out k.csv --camera fl/camera.yaml --filter kalman --imu imu_late.csv
row "heading batch without roll, pitch" 2 Cli.HeadingBatchFromSimulatedSkies "" -- "$H" heading --batch level.csv
row "compare --plot p.xyz" 2 Cli.BadOptionValuesAndOutputsAreNamed "" -- "$H" compare sim/truth.csv sim/truth.csv --plot p.xyz
row "compare, rows back in time" 2 Cli.BadOptionValuesAndOutputsAreNamed "" -- "$H" compare back.csv sim/truth.csv
row "camera coefficients without a model" 2 Camera.UnnamedOrFoldingDistortionIsRefused "" -- "$H" detect sim/images -q --camera unnamed.yaml
row "camera lens that folds the frame" 2 Camera.UnnamedOrFoldingDistortionIsRefused "" -- "$H" detect sim/images -q --camera fold.yaml
row "IMU log in deg/s" 2 Tracker.ImuCsvErrorsNameTheFile "" -- "$H" detect sim/images -q --fps 30 --filter kalman --imu imu_deg.csv
row "compare, a pitch of 95°" 2 Tracker.PitchStaysWithinNinetyDegrees "" -- "$H" compare pitch95.csv sim/truth.csv
row "file name with a newline" 0 RowWriter.OddFileNamesSurviveCsvAndJsonl "python3 -c \"import csv, sys; r = list(csv.reader(open('out.txt'))); print('file kept:', repr(r[1][r[0].index('file')][-14:]))\"" -- "$H" detect names -q --out -
row "file name not UTF-8, JSONL" 0 RowWriter.OddFileNamesSurviveCsvAndJsonl "python3 -c \"import json; print('valid JSON, file', repr(json.loads(open('o.jsonl').readline())['file'][-14:]))\"" -- "$H" detect odd -q --out o.jsonl
exit $((failures > 0))
