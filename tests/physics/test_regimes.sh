#!/bin/sh
# The paper's landing regimes, from gransim runs measured by granstat landings
# (docs/GRANSTAT.md): which cycles the plate pushes each of 8 windows of the
# layer. DESIGN.md s.8 makes this the first check of the model, before any
# pattern is looked at. Small boxes, ~25 CPU-s in all:
#   - Gamma = 3.0, f* = 0.9, N = 6, quasi-2D 60 x 6: f/2 waves, the layer lands
#     every cycle (the single ball's flight is shorter than T below
#     Gamma = sqrt(4 + pi^2) = 3.72).
#   - Gamma = 7.2 (Fig. 7's parameters), same box: f/4, every other cycle (a
#     soft-sphere code lands it every cycle here, DESIGN.md s.8).
#   - Gamma = 9, f* = 0.9, 3D periodic 10 x 10 (Sec. VI, sec6_f3_box.ini): the
#     layer lands every third cycle (f/3).
# Tolerance: at least 7 of the 8 windows in the expected regime over the second
# half of the analysed cycles, each window allowed one miss or one stray push
# (a window may straddle a kink, where the two sides' pushes mix). The runs are
# deterministic; what the tolerance absorbs is another compiler's rounding.
# Usage: test_regimes.sh GRANSIM GRANSTAT SCENEDIR
set -u
GSIM=$1
GSTAT=$2
SCENES=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
pass=0
fail=0

# regime NAME SCENE FROM "FIELD" MIN SETS...: run, then require at least MIN
# windows in the verdict field (1 = every other, 2 = every cycle, 3 = third).
regime() {
    name=$1 scene=$2 from=$3 field=$4 min=$5
    shift 5
    if ! "$GSIM" "$scene" -o "$work/$name.h5" --force --quiet --set output.views=none \
        --set output.store=positions "$@" 2> "$work/$name.err"; then
        echo "FAIL: $name: gransim: $(tail -1 "$work/$name.err")"
        fail=$((fail + 1))
        return
    fi
    "$GSTAT" "$work/$name.h5" landings --from "$from" -o /dev/null > "$work/$name.txt" 2>&1
    v=$(grep 'verdict:' "$work/$name.txt")
    # "verdict: A of 8 windows pushed every other cycle (...), B every cycle (...), C every third cycle (...)"
    a=$(echo "$v" | sed -n 's/.*verdict: \([0-9]*\) of .*/\1/p')
    b=$(echo "$v" | sed -n 's/.* \([0-9]*\) every cycle.*/\1/p')
    c=$(echo "$v" | sed -n 's/.* \([0-9]*\) every third cycle.*/\1/p')
    n=$(echo "$a $b $c" | awk -v f="$field" '{print $f}')
    if [ -n "$n" ] && [ "$n" -ge "$min" ]; then
        echo "ok: $name: $v"
        pass=$((pass + 1))
    else
        echo "FAIL: $name: expected >= $min windows in field $field: ${v:-no verdict: $(tail -2 "$work/$name.txt")}"
        fail=$((fail + 1))
    fi
}

q2d="--set layer.lx=60 --set layer.ly=6 --set run.cycles=30 --set output.frames_per_cycle=8"
# shellcheck disable=SC2086
regime f2_waves "$SCENES/default.ini" 10 2 7 $q2d --set drive.gamma=3.0
# shellcheck disable=SC2086
regime f4_fig7 "$SCENES/default.ini" 10 1 7 $q2d --set drive.gamma=7.2
regime f3_sec6 "$SCENES/sec6_f3_box.ini" 20 3 7 --set run.cycles=60

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
