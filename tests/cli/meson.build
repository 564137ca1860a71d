# Command-line tests: bad input, reproducibility, kill -9, overwrite refusal.
test('gransim-cli', find_program('test_gransim.sh'), args : [gransim_exe],
  suite : 'cli', timeout : 120, is_parallel : false)

# tools/figures.sh and tools/sweep.sh: bad arguments, and a real run of the
# quickest figure and of a 4-cycle sweep (about 40 s).
if is_variable('granrender_exe') and is_variable('granstat_exe')
  test('scripts-cli', find_program('test_scripts.sh'),
    args : [meson.project_source_root(), meson.project_build_root()],
    depends : [gransim_exe, granrender_exe, granstat_exe],
    suite : 'cli', timeout : 300, is_parallel : false)
endif

# gransweep with GNU parallel: a 2-point sweep killed midway and resumed, a
# failing point, bad input, the Slurm scripts of --dry-run (about 30 s).
if is_variable('granstat_exe')
  test('gransweep-cli', find_program('test_gransweep.sh'),
    args : [meson.project_source_root(), meson.project_build_root()],
    depends : [gransim_exe, granstat_exe],
    suite : 'cli', timeout : 300, is_parallel : false)
endif

# The first hour of a new user: the default scene's store and summary line,
# progress lines without a terminal, --help on one screen, --keys, --version
# (about 15 s).
if is_variable('granrender_exe')
  firsthour_deps = [gransim_exe, granrender_exe]
  foreach v : ['granstat_exe', 'granball_exe', 'numerics_exe']
    if is_variable(v)
      firsthour_deps += get_variable(v)
    endif
  endforeach
  test('firsthour', find_program('test_firsthour.sh'),
    args : [meson.project_source_root(), meson.project_build_root(), meson.project_version()],
    depends : firsthour_deps, suite : 'cli', timeout : 180, is_parallel : false)
endif

# sim.h5 in MDAnalysis (python3-mdanalysis) against h5py, the units and the
# layout readers need, and docs/FORMAT.md's Python example (about 10 s).
test('h5md-readers', find_program('test_h5md_readers.sh'),
  args : [meson.project_source_root(), gransim_exe, granstat_exe],
  depends : [gransim_exe, granstat_exe], suite : 'cli', timeout : 180)

# docs/KEYS.md holds every key of `gransim --keys` with the same default.
test('keys-doc', find_program('test_keys_doc.sh'),
  args : [gransim_exe, meson.project_source_root() / 'docs' / 'KEYS.md'],
  depends : [gransim_exe], suite : 'cli', timeout : 60)

# tools/cli: whole-word long options, options named as typed, numbers; and
# granstat --law, the wavelength law's one copy for scripts (under a second).
test_cli_exe = executable('test_cli', 'test_cli.c', dependencies : [cli_dep, engine_dep, cmocka_dep])
test('cli-helper', test_cli_exe, args : [granstat_exe], suite : 'cli', timeout : 30,
  depends : granstat_exe)

# Output files: long paths, two runs on one -o, a full disk (the enospc.so
# LD_PRELOAD shim), --force, output = input, bad output names (about 30 s).
enospc_shim = shared_module('enospc', 'enospc.c', name_prefix : '',
  dependencies : cc.find_library('dl', required : false))
if is_variable('granrender_exe') and is_variable('granstat_exe')
  test('outputs-cli', find_program('test_outputs.sh'),
    args : [gransim_exe, granrender_exe, granstat_exe, enospc_shim],
    depends : [gransim_exe, granrender_exe, granstat_exe, enospc_shim],
    suite : ['cli', 'reliability'], timeout : 300, is_parallel : false)
endif

# Malformed sim.h5 files, written with h5py: both readers refuse each (5 s).
if is_variable('granrender_exe') and is_variable('granstat_exe')
  test('readers-cli', find_program('test_readers.sh'),
    args : [gransim_exe, granrender_exe, granstat_exe],
    depends : [gransim_exe, granrender_exe, granstat_exe],
    suite : ['cli', 'reliability'], timeout : 120, is_parallel : false)
endif

# Scenes refused before any file is made (NaN or trailing text in a protocol,
# no frame in the run, huge field grids, over-long lines, the engine's box
# bound), and hard spheres elastic and smooth by default (about 10 s).
test('scenes-cli', find_program('test_scenes.sh'), args : [gransim_exe],
  suite : ['cli', 'reliability'], timeout : 120, is_parallel : false)

# gransim --resume: runs killed with kill -9 at random moments and resumed
# are h5diff-identical to the runs left alone (riders and TC, a ramped
# Gamma); refusals of complete, foreign, damaged and live files (~23 CPU-s).
test('resume-cli', find_program('test_resume.sh'),
  args : [gransim_exe, meson.project_source_root() / 'assets' / 'scenes'],
  depends : [gransim_exe], suite : ['cli', 'reliability'], timeout : 180, is_parallel : false)

# gransim --save-bed / --bed ([run] common_bed = 2): a run from a bed saved
# under another Gamma is h5diff-identical to the run that settled itself
# (also killed and resumed); the refusals of beds for other bed keys, damaged
# or foreign files; gransweep --reuse-bed against the same sweep without it
# (about 20 CPU-s).
if is_variable('granstat_exe')
  test('bed-cli', find_program('test_bed.sh'),
    args : [meson.project_source_root(), meson.project_build_root()],
    depends : [gransim_exe, granstat_exe],
    suite : ['cli', 'reliability'], timeout : 180, is_parallel : false)
endif
