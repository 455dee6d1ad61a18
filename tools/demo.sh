#!/usr/bin/env bash
# `make demo`: the best end-to-end run the project has, written to ./out.
set -euo pipefail
bin=${1:?usage: demo.sh PATH_TO_POINTGUARD}
# DDS stays on loopback unless the user chose a network through CYCLONEDDS_URI.
exec "$bin" demo --out out
