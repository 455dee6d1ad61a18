#!/usr/bin/env bash
# Regenerates the replay-regression goldens in tests/regression/golden/ (review the diff as
# code: a changed golden is a changed behaviour). Usage: tools/regenerate-goldens.sh [BUILD_DIR]
set -euo pipefail
src="$(cd "$(dirname "$0")/.." && pwd)"
build="$(cd "${1:-$src/build}" && pwd)"
golden="$src/tests/regression/golden"
pg="$build/bin/pointguard"
cd "$build"   # the dataset golden names its dataset relative to the build directory, as ctest runs it
common=(--no-dds --no-video --no-plots)
"$pg" generate static --out regression/dataset-static --duration 2
record() {  # name, run arguments...
  local name="$1"; shift
  rm -rf "$golden/$name"
  "$pg" run "$@" "${common[@]}" --out "$golden/$name" > /dev/null
  rm -f "$golden/$name/targets.csv" "$golden/$name/inputs.csv"   # replay compares log.csv
  echo "golden $name: $(($(wc -l < "$golden/$name/log.csv") - 1)) ticks"
}
record dataset --dataset regression/dataset-static
record sim_occlusion --sim arc --duration 2 --occlusion-avoidance on
record walking --sim static --duration 2.5 --walk
