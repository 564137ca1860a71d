#!/usr/bin/env bash
# sim.h5 in other programs' readers: MDAnalysis' H5MD reader (Debian's
# python3-mdanalysis) opens a default-scene run and reads the same positions,
# velocities, times and box as h5py; every dimensionful dataset but the four
# MDAnalysis reads carries an H5MD `unit` (docs/FORMAT.md, "Units"); the
# event counters are one element with a `names` attribute; the box is an
# element with finite edges; the Python example of docs/FORMAT.md runs as it
# stands and writes its picture. `granstat export-si` makes a copy that
# MDAnalysis opens with its default arguments (convert_units = True): its
# positions, velocities, times and box are the store's times the unit
# factors of sigma = 165 um, g = 9.81 m s^-2, to float32 rounding (1e-6).
#
# usage: test_h5md_readers.sh SOURCE_ROOT GRANSIM GRANSTAT
set -u
src=$(cd "$1" && pwd)
G=$(cd "$(dirname "$2")" && pwd)/$(basename "$2")
S=$(cd "$(dirname "$3")" && pwd)/$(basename "$3")
. "$(dirname "$0")/harness.sh"

# Debian's python3 (h5py, MDAnalysis, matplotlib from tools/setup.sh), not
# whatever python3 comes first on the PATH.
py=/usr/bin/python3
if ! "$py" -c "import h5py, MDAnalysis, matplotlib" 2> py.txt; then
    echo "FAIL: $py lacks h5py, MDAnalysis or matplotlib (tools/setup.sh installs them): $(tail -1 py.txt)"
    exit 1
fi

# The default scene, 2 cycles, storing every particle series (17 frames).
if "$G" "$src/assets/scenes/default.ini" -o sim.h5 --quiet --set run.cycles=2 \
    --set output.store=positions,velocities,angular_velocities 2> g.txt; then ok; else bad "gransim: $(cat g.txt)"; fi

# The SI copy (MDAnalysis converts it to its own units: A, ps, A/ps).
if "$S" sim.h5 export-si -o si.h5md > si.txt 2>&1; then ok; else bad "granstat export-si: $(cat si.txt)"; fi
if "$S" sim.h5 export-si -o si.h5md > si2.txt 2>&1; then
    bad "export-si over an existing file without --force"
elif [ $? -eq 2 ] && grep -q 'si.h5md exists' si2.txt; then ok; else bad "export-si refusal: $(cat si2.txt)"; fi
PYTHONWARNINGS=ignore "$py" - > si_py.out 2>&1 <<'EOF'
import h5py
import numpy as np
import MDAnalysis as mda
from MDAnalysis.coordinates.H5MD import H5MDReader

f = h5py.File("sim.h5", "r")
g = f["/particles/grains"]
L, tau = 165e-6, (165e-6 / 9.81) ** 0.5       # sigma (m) and sqrt(sigma/g) (s)
A = L * 1e10                                    # Angstrom per sigma
r = H5MDReader("si.h5md")                       # the defaults: convert_units=True
bad = []
if r.units != {"time": "s", "length": "nm", "velocity": "m/s", "force": None}:
    bad.append(("units", r.units))
if r.n_frames != 17 or r.n_atoms != g["position/value"].shape[1]:
    bad.append(("shape", r.n_frames, r.n_atoms))
for ts in r:
    k = ts.frame
    if not np.allclose(ts.positions, g["position/value"][k] * A, rtol=1e-6, atol=0):
        bad.append(("position", k))
    # m/s -> A/ps: x 1e10 / 1e12
    if not np.allclose(ts.velocities, g["velocity/value"][k] * (L / tau) * 1e-2, rtol=1e-6, atol=1e-12):
        bad.append(("velocity", k))
    if abs(ts.time - g["position/time"][k] * tau * 1e12) > 1e-9 * max(1.0, ts.time):
        bad.append(("time", k, ts.time))
    e = g["box/edges/value"][k].diagonal() * A
    if not np.allclose(ts.dimensions[:3], e, rtol=1e-6) or list(ts.dimensions[3:]) != [90, 90, 90]:
        bad.append(("box", k, ts.dimensions))
u = mda.Universe("si.h5md")
print(("ok: " if not bad else "FAIL: ") + "MDAnalysis with its defaults reads the SI copy " + str(bad[:3]))
print(("ok: " if u.trajectory.n_frames == 17 else "FAIL: ") + "mda.Universe opens it")
EOF
if [ "$(grep -c '^ok: ' si_py.out)" -eq 2 ]; then ok; else bad "SI copy in MDAnalysis: $(tail -3 si_py.out)"; fi

# Every check below prints "ok: ..." or "FAIL: ..."; exact equality, since
# both readers return the stored float32 / float64 values unchanged, except
# Lz against its formula (1e-9 relative: the same double arithmetic in C).
PYTHONWARNINGS=ignore "$py" - > py.out 2>&1 <<'EOF'
import math
import h5py
import numpy as np
from MDAnalysis.coordinates.H5MD import H5MDReader

def check(name, cond, detail=""):
    print(("ok: " if cond else "FAIL: ") + name + ("" if cond else ": " + str(detail)))

f = h5py.File("sim.h5", "r")
T = int(f.attrs["frames_complete"])
g = f["/particles/grains"]
r = H5MDReader("sim.h5", convert_units=False)
check("frames", r.n_frames == T == 17, (r.n_frames, T))
check("grains", r.n_atoms == g["position/value"].shape[1] == 1920, r.n_atoms)
lx, ly = (float(f["/parameters/layer"].attrs[k]) for k in ("lx", "ly"))
depth = float(f["/parameters/layer"].attrs["depth"])
gam = float(f["/parameters/drive"].attrs["gamma"])
freq = float(f["/parameters/drive"].attrs["frequency"])
lz = 2 * gam / (2 * math.pi * freq) ** 2 + 3 * depth + 10
edges = g["box/edges/value"][:T]
check("box element [T][3][3]", edges.shape == (T, 3, 3), edges.shape)
check("box diag(lx, ly, 2A + 3N + 10)",
      np.all(edges == np.diag(edges[0].diagonal())) and edges[0, 0, 0] == lx and
      edges[0, 1, 1] == ly and abs(edges[0, 2, 2] - lz) < 1e-9 * lz, edges[0])
bad = []
for ts in r:
    k = ts.frame
    if not np.array_equal(ts.positions, g["position/value"][k]): bad.append(("position", k))
    if not np.array_equal(ts.velocities, g["velocity/value"][k]): bad.append(("velocity", k))
    if ts.time != g["position/time"][k]: bad.append(("time", k, ts.time))
    if not np.allclose(ts.dimensions, [lx, ly, lz, 90, 90, 90], rtol=1e-6, atol=0):
        bad.append(("box", k, ts.dimensions))
check("MDAnalysis reads what h5py reads, every frame", not bad, bad[:3])
t = g["position/time"][:T]
check("time rises", np.all(np.diff(t) > 0), t[:3])

ev = f["/observables/events"]
names = [n.decode() if isinstance(n, bytes) else n for n in ev.attrs["names"]]
check("events: one element, 11 named columns",
      ev["value"].shape == (T, 11) and len(names) == 11 and "plate" in names and
      "pair" in names, (ev["value"].shape, names))
plate = ev["value"][:T, names.index("plate")]
check("plate events cumulative", np.all(np.diff(plate) >= 0) and plate[-1] > 0, plate[-3:])

# Units: every value/time dataset of every element, under each of its names
# (hard links included); the particle clock is known by identity.
clock = g["position/time"]
none_by_design = {"/particles/grains/position/value", "/particles/grains/velocity/value",
                  "/particles/grains/box/edges/value"}
want = {"/particles/grains/angular_velocity/value": "tau-1",
        "/observables/plate_position/value": "sigma",
        "/observables/plate_velocity/value": "sigma tau-1",
        "/particles/grains/slab/position/value": "sigma",
        "/particles/grains/slab/velocity/value": "sigma tau-1"}
dimensionless = {"gamma", "phase", "cycle", "events", "count"}
paths = []
def walk(grp, prefix):  # every link name, hard links included (h5py 3.7 has no visit_links)
    for k in grp.keys():
        paths.append(prefix + k)
        if isinstance(grp[k], h5py.Group):
            walk(grp[k], prefix + k + "/")
walk(f, "")
seen, wrong = 0, []
for path in paths:
    p = "/" + path
    if p.split("/")[-1] not in ("value", "time") or not isinstance(f[p], h5py.Dataset):
        continue
    obj = f[p]
    u = obj.attrs.get("unit")
    u = u.decode() if isinstance(u, bytes) else u
    seen += 1
    if p.endswith("/time"):
        exp = None if obj == clock else "tau"
    elif p in none_by_design:
        exp = None
    elif p in want:
        exp = want[p]
    elif p.split("/")[-2] in dimensionless:
        exp = None
    else:
        exp = "?"  # an element this test does not know: add it above
    if u != exp:
        wrong.append((p, u, exp))
check("units on every dimensionful dataset (%d seen)" % seen, not wrong and seen > 20, wrong)
check("units module", f["/h5md/modules/units"].attrs["version"].tolist() == [1, 0] and
      "tau = sqrt(sigma/g)" in str(f["/h5md/modules/units"].attrs["system"]), "")
EOF
okn=$(grep -c '^ok: ' py.out)
badn=$(grep -c '^FAIL: ' py.out)
pass=$((pass + okn))
if [ "$badn" -gt 0 ] || [ "$okn" -lt 10 ]; then
    fail=$((fail + badn + 1))
    cat py.out
fi

# The docs' Python example, as it stands, on this file.
sed -n '/^```python$/,/^```$/p' "$src/docs/FORMAT.md" | sed '1d;$d' > example.py
if [ -s example.py ] && PYTHONWARNINGS=ignore "$py" example.py > ex.out 2>&1 &&
    grep -q '^height field 17 x 80: mean [0-9.]* sigma$' ex.out &&
    grep -q '^MDAnalysis: 17 frames of 1920 grains' ex.out &&
    [ "$(head -c 8 height.png | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a ]; then
    ok
else
    bad "docs/FORMAT.md's Python example: $(tail -3 ex.out)"
fi

echo "h5md readers: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
