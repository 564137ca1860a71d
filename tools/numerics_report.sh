#!/bin/sh
# Regenerate tests/bench/numerics/REPORT.md and its PNG plots (issue 5).
#
#   tools/numerics_report.sh            full report (about 13 CPU minutes)
#   tools/numerics_report.sh --quick    fewer seeds and cycles (about 3.5 CPU minutes)
#   tools/numerics_report.sh --only bed,wave   sections: bounce,gas,com,bed,stat,wave,bubble,stiff
#
# BUILD names the meson build directory (default build-num, set up with
# -Drender=false if missing). Extra arguments go to the numerics program.
set -eu
cd "$(dirname "$0")/.."
BUILD=${BUILD:-build-num}
if [ ! -d "$BUILD" ]; then
    meson setup "$BUILD" -Drender=false
fi
ninja -C "$BUILD" tools/numerics
mkdir -p tests/bench/numerics
exec "$BUILD/tools/numerics" --out tests/bench/numerics "$@"
