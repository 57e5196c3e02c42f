#!/usr/bin/env bash
# Two builds' benchmarks run alternately (A, B, A, B, ...) so that the machine's drift cancels in
# the pair ratios; prints each benchmark's medians and the median of the B/A ratios.
#   scripts/bench_ab.sh A/bench_ghld B/bench_ghld [ROUNDS] [BENCHMARK...]
set -euo pipefail
A=${1:?usage: bench_ab.sh BENCH_A BENCH_B [ROUNDS] [BENCHMARK...]}
B=${2:?usage: bench_ab.sh BENCH_A BENCH_B [ROUNDS] [BENCHMARK...]}
ROUNDS=${3:-6}
shift $(( $# < 3 ? $# : 3 ))
BENCHES=("$@")
[ ${#BENCHES[@]} -gt 0 ] || BENCHES=(BM_Detect/default/0 BM_Detect/default/1 BM_Detect/default/3 BM_Detect/default_dev/1
                                     BM_Detect/paper/1 BM_DetectHsv/rendered/1 BM_Segment/rendered/1)
ms() {  # binary, benchmark: real time in ms
  "$1" --benchmark_filter="^$2\$" --benchmark_min_time=${MIN_TIME:-0.3} --benchmark_format=json 2>/dev/null |
    python3 -c 'import json, sys
r = json.load(sys.stdin)["benchmarks"][0]
print(r["real_time"] * {"ns": 1e-6, "us": 1e-3, "ms": 1, "s": 1e3}[r["time_unit"]])'
}
printf '%-28s %10s %10s  %s\n' benchmark "A (ms)" "B (ms)" "B/A per pair -> median"
for bm in "${BENCHES[@]}"; do
  a=() b=()
  for _ in $(seq "$ROUNDS"); do a+=("$(ms "$A" "$bm")"); b+=("$(ms "$B" "$bm")"); done
  python3 - "$bm" "${a[*]}" "${b[*]}" <<'PY'
import statistics as st, sys
a = [float(x) for x in sys.argv[2].split()]
b = [float(x) for x in sys.argv[3].split()]
r = [y / x for x, y in zip(a, b)]
print(f"{sys.argv[1]:28s} {st.median(a):10.3f} {st.median(b):10.3f}  {' '.join(f'{x:.2f}' for x in r)} -> {st.median(r):.3f}")
PY
done
