#!/usr/bin/env bash
# Runs every libFuzzer target in BUILD/bin/fuzz (or the NAMEs given) for SECONDS each, or until
# FUZZ_RUNS executions when that comes first, PARALLEL at a time, from its committed seeds
# (tests/fuzz/corpus/NAME) into BUILD/fuzz-corpus/NAME, and prints each one's executions,
# coverage (edges) and whether it found a crash (BUILD/fuzz-findings/NAME/crash-*, timeout-*,
# leak-*, oom-*: outside the corpus, so that the next run does not start from them). Usage: fuzz.sh BUILD SECONDS PARALLEL [NAME...]
set -uo pipefail
build=$1 seconds=$2 parallel=${3:-2}
shift 3 2>/dev/null || shift $#
runs=${FUZZ_RUNS:--1}
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
export CYCLONEDDS_URI="file://$here/app/dds/cyclonedds-loopback.xml"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export LSAN_OPTIONS=suppressions=$here/tools/lsan.supp  # Debian libraries' own leaks, each with its test
logs=$build/fuzz-logs
mkdir -p "$logs"
run_one() {
  local binary=$1 name
  name=$(basename "$binary" | sed 's/^fuzz_//')
  mkdir -p "$build/fuzz-corpus/$name" "$build/fuzz-findings/$name"
  "$binary" -max_total_time="$2" -runs="$runs" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$build/fuzz-findings/$name/" "$build/fuzz-corpus/$name" "$here/tests/fuzz/corpus/$name" \
    >"$logs/$name.log" 2>&1
  local code=$?
  local execs cov
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$logs/$name.log" | tail -1 | grep -o '[0-9]*$')
  cov=$(grep -o 'cov: [0-9]*' "$logs/$name.log" | tail -1 | grep -o '[0-9]*')
  printf '%-18s exit %d  executions %s  cov %s edges  %s\n' "$name" "$code" "${execs:-?}" "${cov:-?}" \
    "$(ls "$build/fuzz-findings/$name" | head -3 | tr '\n' ' ')"
}
export -f run_one
export build logs here runs
if [ $# -gt 0 ]; then
  printf "$build/bin/fuzz/fuzz_%s\n" "$@"
else
  ls "$build"/bin/fuzz/fuzz_*
fi | xargs -P "$parallel" -I{} bash -c 'run_one {} '"$seconds"
