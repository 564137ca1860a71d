#!/usr/bin/env bash
# gransim --save-bed / --bed and gransweep --reuse-bed ([run] common_bed = 2):
#  - a bed saved under Gamma = 3.0 runs Gamma = 7.2 (riders, the TC model),
#    a ramped protocol and Gamma = 3.0 itself into files h5diff finds
#    identical to the runs that settled themselves: every series, the event
#    counters, /checkpoint, every attribute (h5dump identical but for the
#    file's name); a run from the bed killed with kill -9 and resumed is too;
#  - --save-bed killed half-way leaves no BED (at most its .part);
#  - refused with exit 2 and one line, no output made: a bed for another
#    seed, depth, f*, material or settle_cycles (the message names the file,
#    the key, the bed's value and the scene's), a scene without common_bed =
#    2, an existing BED without --force (left byte for byte), a missing file,
#    a store that is not a bed, another version, a NaN position (checksum),
#    a grain moved out of the box with the checksum made to match (the
#    engine's check), a bad keys attribute, and options that do not go
#    together;
#  - gransweep --reuse-bed on 2 Gammas x 2 seeds saves one bed per seed and
#    gives sim.h5 files identical to the same sweep without it; a scene
#    without common_bed = 2 is refused before any folder is made.
# About 20 CPU-s (45 s of wall time on two loaded cores).
#
# usage: test_bed.sh SOURCE_ROOT BUILD_DIR
set -u
src=$(cd "$1" && pwd)
build=$(cd "$2" && pwd)
. "$(dirname "$0")/harness.sh"
need_h5py
G=$build/tools/gransim
GSW=$build/tools/gransweep
scene=$src/assets/scenes/default.ini

# 24 x 4, N = 6 (576 grains), 4 cycles of 8 frames: every particle series
# and the side and top views.
S=(--set layer.lx=24 --set run.cycles=4 --set run.common_bed=2
   --set output.views=side,top --set output.store=positions,velocities,angular_velocities)

# same NAME A B: h5diff finds no difference and h5dump differs only in the name.
same() {
    if ! h5diff "$2" "$3" > h5diff.txt 2>&1; then
        bad "$1: h5diff $2 $3: $(head -3 h5diff.txt)"
    elif ! diff <(h5dump "$2" | tail -n +2) <(h5dump "$3" | tail -n +2) > /dev/null; then
        bad "$1: h5dump of $2 and $3 differ"
    else
        ok
    fi
}

# --- the bed, saved under another Gamma than the runs below
"$G" "$scene" "${S[@]}" --set drive.gamma=3.0 --save-bed bed.h5 2> save.err
rc=$?
if [ $rc -eq 0 ] && [ -f bed.h5 ] && ! ls bed.h5.*.part > /dev/null 2>&1 &&
    [ "$(wc -l < save.err)" -eq 1 ] && grep -q "bed.h5: a bed of 576 grains" save.err; then
    ok
else
    bad "--save-bed: rc $rc, $(cat save.err)"
fi
h5dump -a /content bed.h5 > bed.txt 2>&1
h5dump -a /bed/keys bed.h5 > keys.txt 2>&1
if grep -q '"bed"' bed.txt && grep -q '"layer.seed=1"' keys.txt && grep -q '"run.common_bed=2"' keys.txt &&
    ! grep -q 'drive.gamma' keys.txt; then
    ok
else
    bad "bed.h5: no content = \"bed\" and bed keys without drive.gamma: $(head -20 bed.txt)"
fi

# --- the key property: from the bed = settled by itself
for d in "drive.gamma=7.2" "drive.protocol=ramp 2 to 8 until 3, then 8" "drive.gamma=3.0"; do
    rm -f self.h5 frombed.h5
    "$G" "$scene" "${S[@]}" --set "$d" -o self.h5 --quiet &&
        "$G" "$scene" "${S[@]}" --set "$d" --bed bed.h5 -o frombed.h5 --quiet
    rc=$?
    if [ $rc -ne 0 ]; then bad "$d: a run failed (rc $rc)"; continue; fi
    same "$d" self.h5 frombed.h5
done
# h5diff of the counters alone, to say it in the log
if h5diff self.h5 frombed.h5 /observables/events/value > /dev/null; then ok; else bad "counters differ"; fi

# --- a run from the bed killed and resumed: the same file
rm -f self.h5 killed.h5 killed.h5.*.part
"$G" "$scene" "${S[@]}" --set run.cycles=16 -o self.h5 --quiet
"$G" "$scene" "${S[@]}" --set run.cycles=16 --bed bed.h5 -o killed.h5 --quiet &
pid=$!
n=""
for _ in $(seq 400); do
    n=$(HDF5_USE_FILE_LOCKING=FALSE h5dump -a /frames_complete killed.h5 2> /dev/null | sed -n 's/^ *(0): *//p')
    [ -n "$n" ] && [ "$n" -ge 30 ] && break
    kill -0 $pid 2> /dev/null || break
    sleep 0.05
done
if kill -9 $pid 2> /dev/null; then
    wait $pid 2> /dev/null
    echo "killed the run from the bed at frames_complete = ${n:-none}"
    if "$G" --resume killed.h5 --quiet 2> resume.err; then
        same "resumed run from the bed" self.h5 killed.h5
    else
        bad "--resume killed.h5: $(cat resume.err)"
    fi
else
    wait $pid
    echo "the run from the bed ended before it could be killed (rc $?): compared as it is"
    same "run from the bed" self.h5 killed.h5
fi

# --- --save-bed killed half-way: no BED
"$G" "$scene" "${S[@]}" --set layer.lx=80 --set run.settle_cycles=60 --save-bed cut.h5 --quiet &
pid=$!
sleep 0.3
kill -9 $pid 2> /dev/null
wait $pid 2> /dev/null
if [ ! -e cut.h5 ]; then ok; else bad "--save-bed killed: cut.h5 exists"; fi
rm -f cut.h5.*.part

# --- refusals: exit 2, one line, no output
expect_bad() { # NAME WANT ARGS...: run gransim ARGS -o out.h5, refused, no out.h5
    local name=$1 want=$2
    shift 2
    rm -f out.h5
    "$G" "$@" -o out.h5 --quiet 2> stderr.txt
    refused "$name" $? "$want" out.h5
}
expect_bad seed "bed.h5: [layer] seed: the bed's is 1, the scene's 2" "$scene" "${S[@]}" --set layer.seed=2 --bed bed.h5
expect_bad depth "bed.h5: [layer] depth: the bed's is 6, the scene's 5" "$scene" "${S[@]}" --set layer.depth=5 --bed bed.h5
expect_bad fstar "bed.h5: [drive] fstar: the bed's is 0.9, the scene's 0.8" "$scene" "${S[@]}" --set drive.fstar=0.8 --bed bed.h5
expect_bad mu "bed.h5: [material] mu: the bed's is 0.5, the scene's 0.3" "$scene" "${S[@]}" --set material.mu=0.3 --bed bed.h5
expect_bad settle "bed.h5: [run] settle_cycles: the bed's is 1, the scene's 2" "$scene" "${S[@]}" --set run.settle_cycles=2 --bed bed.h5
expect_bad common_bed "bed.h5: [run] common_bed: the bed's is 2, the scene's 1" "$scene" "${S[@]}" --set run.common_bed=1 --bed bed.h5
expect_bad missing "nobed.h5: no such file" "$scene" "${S[@]}" --bed nobed.h5
"$G" "$scene" "${S[@]}" --set run.cycles=1 -o store.h5 --quiet
expect_bad store "store.h5: not a bed" "$scene" "${S[@]}" --bed store.h5
echo "not HDF5" > text.h5
expect_bad text "text.h5: not an HDF5 file" "$scene" "${S[@]}" --bed text.h5
expect_bad resume "--resume takes no" --resume self.h5 --bed bed.h5
rm -f other.h5
"$G" "$scene" "${S[@]}" --set run.common_bed=1 --save-bed other.h5 2> stderr.txt
refused save_common_bed $? "--save-bed: [run] common_bed = 1: a bed needs common_bed = 2" other.h5
"$G" "$scene" "${S[@]}" --save-bed other.h5 -o x.h5 2> stderr.txt
refused save_with_o $? "--save-bed writes the bed alone" other.h5
cp bed.h5 keep.h5
"$G" "$scene" "${S[@]}" --save-bed bed.h5 2> stderr.txt
refused save_exists $? "bed.h5 exists; choose another --save-bed or pass --force" no-such-file
if cmp -s bed.h5 keep.h5; then ok; else bad "a refused --save-bed changed bed.h5"; fi
if "$G" "$scene" "${S[@]}" --save-bed bed.h5 --force --quiet && [ -f bed.h5 ]; then ok; else bad "--save-bed --force"; fi

# damaged beds (h5py): each refused naming the file
damage() { # NAME WANT PYTHON: copy bed.h5 to NAME.h5, run PYTHON on f, refused
    cp bed.h5 "$1.h5"
    $PY - "$1.h5" << EOF
import sys, h5py, numpy as np
f = h5py.File(sys.argv[1], "r+")
$3
f.close()
EOF
    expect_bad "$1" "$1.h5: $2" "$scene" "${S[@]}" --bed "$1.h5"
}
damage nan "/checkpoint: slot0/clock_int: checksum mismatch" '
g = f["/checkpoint/slot0/grain_real"]; a = g[...]; a[3, 1] = np.nan; g[...] = a'
damage version "saved by gransim 0.0.1" '
f.attrs["version"] = np.bytes_("0.0.1")'
damage keys "/bed attribute keys must be" '
f["/bed"].attrs["keys"] = np.arange(3)'
damage nokeys "/bed keys: no value of layer.seed" '
k = [x for x in f["/bed"].attrs["keys"] if not x.startswith(b"layer.seed=")]
f["/bed"].attrs["keys"] = np.array(k)'
# a grain out of the box, the checksum recomputed (checkpoint.c image_sum):
# only the engine's own check can tell
damage outside "/checkpoint: the bed fails the engine's check (invariant: grain 0 at 29 is outside its cell" '
s = f["/checkpoint/slot0"]
a = s["grain_real"][...]; a[0, 1] = 24.0 + 5.0; s["grain_real"][...] = a
cint = s["clock_int"][...]; cint[7] = 0
h = 0xcbf29ce484222325
for name in ["grain_real", "grain_int", "event_real", "event_int", "cell_head", "clock_real", "clock_int"]:
    w = (cint if name == "clock_int" else s[name][...]).astype(np.float64 if "real" in name else np.int64)
    for x in w.reshape(-1).view(np.uint64):
        h = ((h ^ int(x)) * 0x100000001b3) & 0xFFFFFFFFFFFFFFFF
cint[7] = np.array([h], dtype=np.uint64).view(np.int64)[0]; s["clock_int"][...] = cint'

# --- gransweep --reuse-bed: one bed per seed, the same files as without
if command -v parallel > /dev/null && [ -x "$build/tools/granstat" ]; then
    T0=(--set layer.lx=20 --set layer.depth=4 --set run.cycles=2 --set output.store=positions
        --set output.views=none)
    T=("${T0[@]}" --set run.common_bed=2)
    "$GSW" "$scene" --vary drive.gamma=3.0,7.2 --seeds 2 "${T[@]}" --reuse-bed -o sw1 --jobs 2 > sw1.log 2>&1
    rc1=$?
    "$GSW" "$scene" --vary drive.gamma=3.0,7.2 --seeds 2 "${T[@]}" -o sw2 --jobs 2 > sw2.log 2>&1
    rc2=$?
    nbeds=$(ls sw1/beds/*.h5 2> /dev/null | wc -l)
    nsaved=$(grep -c "saved the bed" sw1.log)
    if [ $rc1 -eq 0 ] && [ $rc2 -eq 0 ] && [ "$nbeds" -eq 2 ] && [ "$nsaved" -eq 2 ]; then
        ok
    else
        bad "gransweep --reuse-bed: rc $rc1/$rc2, $nbeds beds, $nsaved saved: $(tail -3 sw1.log)"
    fi
    for p in p001 p002 p003 p004; do same "sweep $p" "sw1/$p/sim.h5" "sw2/$p/sim.h5"; done
    rm -rf outdir
    "$GSW" "$scene" --vary drive.gamma=3.0,7.2 "${T0[@]}" --set run.common_bed=1 --reuse-bed \
        -o outdir --jobs 2 > stdout.txt 2> stderr.txt
    refused sweep_common_bed $? "--reuse-bed: point p001 (drive.gamma=3.0): gransim: --bed-keys: [run] common_bed = 1" outdir
else
    echo "gransweep --reuse-bed not tested: GNU parallel or granstat missing"
fi

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
