#!/usr/bin/env bash
# The runtime's real-time loop benchmark with the conditions it ran under.
#   tools/realtime-bench.sh [BUILD_DIR] [SECONDS]     (defaults: build, 10)
# Prints the machine (kernel, CPUs, load) and then bench_runtime's lateness table:
# 200 Hz on absolute deadlines, SCHED_OTHER beside SCHED_FIFO + mlockall.
set -euo pipefail
build=${1:-build}
seconds=${2:-10}
bench="$build/bin/bench/bench_runtime"
[ -x "$bench" ] || { echo "no $bench: build the bench_runtime target first" >&2; exit 1; }
echo "kernel: $(uname -r) ($(uname -v | grep -o 'PREEMPT[_A-Z]*' || echo 'no PREEMPT flag'))"
echo "cpus: $(nproc); load average: $(cut -d' ' -f1-3 /proc/loadavg)"
POINTGUARD_BENCH_LOOP_SECONDS=$seconds "$bench" --benchmark_filter='BM_LoopLateness200Hz' \
  --benchmark_counters_tabular=true
