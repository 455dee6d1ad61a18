#!/usr/bin/env bash
# A 60 s --realtime vision-in-the-loop run on this machine: the 200 Hz control thread's
# deadline-miss fraction and wake-up lateness (the issue's acceptance: misses <= 0.5 %).
# Usage: tools/realtime-bench.sh [BUILD_DIR] [SECONDS]
set -euo pipefail
src="$(cd "$(dirname "$0")/.." && pwd)"
build="$(cd "${1:-$src/build}" && pwd)"
seconds="${2:-60}"
out="$(mktemp -d /tmp/pointguard-realtime-bench.XXXXXX)"
"$build/bin/pointguard" run --sim arc --realtime --duration "$seconds" --no-video --no-plots --out "$out" > "$out/console.txt"
python3 - "$out/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
loop, late = s["loop"], s["lateness_us"]
releases = loop["ticks"] + loop["skipped_periods"]
print(f"realtime bench: {s['run_s']:.1f} s, {releases} releases, {loop['deadline_misses']} deadline misses "
      f"({100 * loop['miss_fraction']:.3f} %), wake-up lateness median {late['median']:.1f} us, "
      f"p99 {late['p99']:.1f} us, max {late['max']:.1f} us")
print(f"  step time median {s['step_time_us']['median']:.1f} us, p99 {s['step_time_us']['p99']:.1f} us; "
      f"perception frames {s['frames']}; {s['realtime']['sched_fifo']['detail'] or 'SCHED_FIFO granted'}; "
      f"mlockall {s['realtime']['mlockall']['detail'] or 'granted'}")
sys.exit(0 if loop["miss_fraction"] <= 0.005 else 1)
PY
echo "  outputs: $out"
