#!/usr/bin/env bash
# Engine benchmarks: prints the figures of tests/bench/RESULTS.md.
# usage: tests/bench/run_engine.sh [BUILD_DIR]   (about 5 minutes on 2 cores)
set -euo pipefail
cd "$(dirname "$0")/../.."
b=${1:-build}
ninja -C "$b" tests/bench/bench_engine > /dev/null
x="$b/tests/bench/bench_engine"
echo "# $(date -u +%F) $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2) x $(nproc), $(git rev-parse --short HEAD)"
for phi in 0.30 0.40 0.49; do "$x" hs 108000 "$phi" 10; done
for n in 10000 100000 1000000; do "$x" hs "$n" 0.40 5; done
"$x" layer assets/scenes/bench_q2d.ini 10
"$x" layer assets/scenes/bench_3d.ini 2
