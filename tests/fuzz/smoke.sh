#!/usr/bin/env bash
# ctest's libFuzzer smoke run of one target: replay its crash regressions, then fuzz for a
# few seconds from its committed seeds into a scratch corpus (the committed one is never
# written). Usage: smoke.sh BINARY CORPUS REGRESSIONS SCRATCH SECONDS
set -euo pipefail
binary=$1 corpus=$2 regressions=$3 scratch=$4 seconds=$5
mkdir -p "$scratch" "$scratch-findings"
if compgen -G "$regressions/*" >/dev/null; then
  "$binary" "$regressions"/* 2>&1 | tail -n 3
fi
"$binary" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
  -artifact_prefix="$scratch-findings/" "$scratch" "$corpus" 2>&1 | tail -n 25
