#!/usr/bin/env bash
# Cyclone DDS's own loopback latency on this machine: ddsperf ping/pong at 200 Hz for a
# bounded time, with pointguard's loopback-only configuration. Prints ddsperf's per-second
# round-trip statistics; the one-way latency is half the round trip.
#   tools/dds-latency.sh [SECONDS=10] [DOMAIN=198]
set -euo pipefail
seconds=${1:-10}
domain=${2:-198}
here=$(cd "$(dirname "$0")/.." && pwd)
export CYCLONEDDS_URI="file://${here}/app/dds/cyclonedds-loopback.xml"
command -v ddsperf >/dev/null || { echo "ddsperf not found (Debian package cyclonedds-tools)" >&2; exit 1; }

ddsperf -i "$domain" -D "$((seconds + 2))" pong >/dev/null 2>&1 &
pong=$!
trap 'kill "$pong" 2>/dev/null || true' EXIT
sleep 0.5
ddsperf -i "$domain" -D "$seconds" ping 200Hz | grep ' size '
wait "$pong" || true
trap - EXIT
