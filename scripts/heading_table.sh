#!/usr/bin/env bash
# The heading figures of docs/results.md and the README: rendered 640×512 mosaics (90° lens, tilt
# uniform in ±30°, DoP noise 2 %), seeds 1911–1915 (not used for any choice), solved by the sun
# vector from every pixel (the default) and by seed 001's scan. Prints, per sky, the error against
# the rendered heading by sun elevation and by tilt, and how often the 1σ holds it.
# Usage: scripts/heading_table.sh [BUILD_DIR] [ROWS]   (default 200 rows per sky)
set -euo pipefail
H=$(cd "${1:-build}" && pwd)/horizon
ROWS=${2:-200}
W=out/heading-table
mkdir -p "$W"
# name | seed | simulate options
SKIES=("clear|1911|--sun-elevation 10,80"
       "clouds-30|1912|--clouds 0.3"
       "sun-in-view|1913|--sun-in-view --sun-elevation 40,80"
       "multiple-scattering|1914|--multiple-scattering"
       "sun-above-85|1915|--sun-elevation 85,89.9")
for entry in "${SKIES[@]}"; do
  IFS='|' read -r name seed opts <<< "$entry"
  d="$W/$name"
  if [ ! -f "$d/truth.csv" ]; then
    rm -rf "$d"
    # shellcheck disable=SC2086
    "$H" simulate "$d" --sky --mosaic --frames "$ROWS" --seed "$seed" $opts > /dev/null
  fi
  for method in sun-vector scan; do
    [ "$method" = scan ] && [ "$name" != clear ] && continue
    echo "### $name ($opts), $method"
    echo
    (cd "$d" && "$H" heading --batch batch.csv --camera camera.yaml --truth truth.csv --method "$method" \
      --out "heading-$method.csv" 2> /dev/null) | grep -v '^$' || true
    echo
  done
done
