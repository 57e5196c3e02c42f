#!/usr/bin/env bash
# The speed table of README.md and docs/performance.md: Google Benchmark medians (one thread,
# repetitions of each benchmark) of the end-to-end detectors at the four benchmark sizes.
#   scripts/speed_table.sh [BUILD_DIR] [REPETITIONS]
# Prints a Markdown table. `make bench` runs every benchmark; this runs the table's only.
set -euo pipefail
B=${1:-build}
REPS=${2:-5}
json=$(mktemp)
trap 'rm -f "$json"' EXIT
"$B/bench/bench_ghld" --benchmark_filter='^BM_(Detect|DetectHsv|Dehaze)/' --benchmark_repetitions="$REPS" \
  --benchmark_report_aggregates_only=true --benchmark_format=json --benchmark_out="$json" \
  --benchmark_out_format=json > /dev/null
python3 - "$json" <<'PY'
import json, sys
runs = json.load(open(sys.argv[1]))["benchmarks"]
med = {r["run_name"]: r for r in runs if r.get("aggregate_name") == "median"}
sizes = ["240×150", "480×300", "480×480", "1920×1200"]
rows = [("ghld default (rendered frame)", "BM_Detect/default"),
        ("ghld default (dev frame, resized)", "BM_Detect/default_dev"),
        ("ghld default at full resolution", "BM_Detect/full_resolution"),
        ("ghld paper preset (rendered / dev frame)", "BM_Detect/paper", "BM_Detect/paper_dev"),
        ("hsv default (rendered / dev frame)", "BM_DetectHsv/rendered", "BM_DetectHsv/dev"),
        ("dehazing front end (rendered / dev frame)", "BM_Dehaze/rendered", "BM_Dehaze/dev")]
def ms(name):
    r = med.get(name)
    if r is None: return None
    t = r["real_time"]
    return {"ns": t / 1e6, "us": t / 1e3, "ms": t, "s": t * 1e3}[r["time_unit"]]
def fmt(v):
    return "–" if v is None else (f"{v:.3f}" if v < 1 else f"{v:.2f}" if v < 10 else f"{v:.1f}")
print("| median time per frame | " + " | ".join(sizes) + " |")
print("|---|" + "---|" * len(sizes))
for label, *names in rows:
    cells = []
    for i in range(len(sizes)):
        vals = [ms(f"{n}/{i}") for n in names]
        cells.append("–" if all(v is None for v in vals) else " / ".join(fmt(v) for v in vals) + " ms")
    print(f"| {label} | " + " | ".join(cells) + " |")
allocs = [med.get(f"BM_Detect/default/{i}", {}).get("allocs_per_frame") for i in range(len(sizes))]
print("| heap allocations per frame, ghld default | " + " | ".join("–" if a is None else f"{a:g}" for a in allocs) + " |")
PY
