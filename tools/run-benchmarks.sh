#!/usr/bin/env bash
# Runs every Google Benchmark binary in the given folder, one after the other.
# Each binary prints the comparison it exists for (docs/benchmarks.md).
set -euo pipefail
dir=${1:?usage: run-benchmarks.sh BENCH_DIR}
shopt -s nullglob
benches=("$dir"/bench_*)
[ ${#benches[@]} -gt 0 ] || { echo "no benchmarks in $dir" >&2; exit 1; }
for bench in "${benches[@]}"; do
  [ -x "$bench" ] || continue
  echo "=== $(basename "$bench")"
  "$bench" --benchmark_counters_tabular=true "${@:2}"
done
