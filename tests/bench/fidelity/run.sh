#!/bin/bash
# run.sh NAME [--set KEY=VALUE]...: one wavelength run of docs/FIDELITY.md.
# Quasi-2D layer (ly = 10, N = 6) from assets/scenes/default.ini, only the top
# surface stored (views = top, store = none, 4 frames per cycle), then
# `granstat wavelength --every 25` writes lambda/H per window of 25 cycles
# into NAME.csv (its summary in NAME.sum; W sets another window length).
# GSIM, GSTAT (default build/tools/gransim, granstat) and OUT (default .) may be set.
# Example: run.sh f1.0 --set layer.lx=300 --set drive.gamma=3.0 --set drive.fstar=1.0 --set run.cycles=150
set -u
here=$(cd "$(dirname "$0")/../../.." && pwd)
name=${1:?usage: run.sh NAME [--set KEY=VALUE]...}
shift
out=${OUT:-.}
gsim=${GSIM:-$here/build/tools/gransim}
gstat=${GSTAT:-$here/build/tools/granstat}
/usr/bin/time -f "%U %e" -o "$out/$name.time" "$gsim" "$here/assets/scenes/default.ini" \
    -o "$out/$name.h5" --quiet --set layer.ly=10 --set layer.depth=6 \
    --set output.frames_per_cycle=4 --set output.views=top --set output.store=none "$@" \
    > "$out/$name.log" 2>&1 || { echo "run.sh: $name: gransim failed: $(tail -1 "$out/$name.log")" >&2; exit 1; }
"$gstat" "$out/$name.h5" wavelength --every "${W:-25}" -o "$out/$name.csv" > "$out/$name.sum" ||
    { echo "run.sh: $name: granstat failed" >&2; exit 1; }
