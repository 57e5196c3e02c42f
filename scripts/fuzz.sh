#!/usr/bin/env bash
# Runs every libFuzzer target of BUILD (configured with HORIZON_FUZZ) from its seed corpus in
# fuzz/corpus/, until RUNS executions or SECONDS seconds, JOBS targets at a time, and prints a
# table of the executions each made. New corpus entries go to BUILD/fuzz-corpus/ (the committed
# seeds stay as they are); a finding is kept in BUILD/fuzz-findings/<target>/ and the script exits 1.
# Usage: scripts/fuzz.sh BUILD [SECONDS] [RUNS] [JOBS]
set -uo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:?usage: scripts/fuzz.sh BUILD [SECONDS] [RUNS] [JOBS]}
SECONDS_EACH=${2:-600}
RUNS=${3:-1000000}
JOBS=${4:-$(nproc)}
TARGETS=$(ls fuzz/corpus)
mkdir -p "$BUILD/fuzz-logs"

run_one() {
  local t=$1 work="$BUILD/fuzz-corpus/$1" found="$BUILD/fuzz-findings/$1/"
  mkdir -p "$work" "$found"
  # -close_fd_mask=3: the targets' own messages (every bad input is reported) stay out of the log;
  # libFuzzer's report of a finding still reaches it.
  "$BUILD/fuzz/$t" "$work" "fuzz/corpus/$t" -runs="$RUNS" -max_total_time="$SECONDS_EACH" -timeout=20 \
    -rss_limit_mb=2560 -close_fd_mask=3 -print_final_stats=1 -artifact_prefix="$found" \
    > "$BUILD/fuzz-logs/$t.log" 2>&1
}

status=0
declare -A pid_of
for t in $TARGETS; do
  [ -x "$BUILD/fuzz/$t" ] || { echo "fuzz: $BUILD/fuzz/$t is not built (make fuzz builds it)" >&2; exit 2; }
  while [ "$(jobs -rp | wc -l)" -ge "$JOBS" ]; do wait -n; done
  run_one "$t" &
  pid_of[$t]=$!
done
echo "| target | executions | seconds | corpus | result |"
echo "|---|---:|---:|---:|---|"
for t in $TARGETS; do
  wait "${pid_of[$t]}"
  rc=$?
  log="$BUILD/fuzz-logs/$t.log"
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)
  secs=$(grep -o 'stat::average_exec_per_sec: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)
  corpus=$(ls "$BUILD/fuzz-corpus/$t" | wc -l)
  if [ "$rc" -eq 0 ]; then
    result="no finding"
  else
    result="FINDING (exit $rc): $(ls "$BUILD/fuzz-findings/$t" | head -1), see $log"
    status=1
  fi
  [ -n "$secs" ] && [ "$secs" -gt 0 ] && secs=$(( ${execs:-0} / secs )) || secs="?"
  echo "| $t | ${execs:-?} | $secs | $corpus | $result |"
done
exit $status
