#!/usr/bin/env bash
# Wall-clock time of `rideheight paper` end to end (release build), median of 5 runs.
# Usage: bash bench/paper_time.sh
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build -q --release -p rideheight
out=$(mktemp -d)
ts=()
for i in 1 2 3 4 5; do
  s=$(date +%s.%N)
  ./target/release/rideheight paper --out "$out/paper" > /dev/null
  e=$(date +%s.%N)
  ts+=("$(echo "$e - $s" | bc -l)")
done
printf '%s\n' "${ts[@]}" | sort -n | sed -n 3p | xargs printf 'rideheight paper, median of 5 runs on %s cores: %.3f s\n' "$(nproc)"
rm -rf "$out"
