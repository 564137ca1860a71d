# The simulation library: no GL, no video here (DESIGN.md section 1).
engine_src = files(
  'scene.c', 'drive.c', 'rng.c', 'collide.c', 'predict.c', 'grid.c',
  'calendar.c', 'frame.c', 'sim.c', 'sim_predict.c', 'checkpoint.c', 'audit.c', 'bed.c', 'h5store.c', 'h5attr.c', 'h5read.c', 'outfile.c',
)
# The layer's geometry, the view fields, the inelastic ball, and the small shared modules: the
# formulas used twice (phys), error lines (errmsg), the clock (wallclock).
engine_src += files('geom.c', 'fields.c', 'ball.c', 'phys.c', 'errmsg.c', 'wallclock.c')
engine_inc = include_directories('.')
# Built once (position-independent objects), kept twice: the programs and
# tests link the static archive (engine_dep), so an installed gransim needs no
# library path; the shared libgranengine.so.<version> with its headers and
# gransim.pc is installed for other programs (examples/minimal.c).
engine_both = both_libraries('granengine', engine_src,
  include_directories : engine_inc,
  dependencies : [m_dep, hdf5_dep, inih_dep],
  version : meson.project_version(), soversion : meson.project_version().split('.')[0],
  install : true)
engine_lib = engine_both.get_static_lib()
engine_dep = declare_dependency(link_with : engine_lib,
  include_directories : engine_inc,
  dependencies : [m_dep, hdf5_dep, inih_dep])

# The public API: a scene, a run, its store and the one reader of sim.h5.
engine_headers = files('scene.h', 'frame.h', 'sim.h', 'h5fill.h', 'h5store.h', 'h5read.h', 'geom.h', 'fields.h')
install_headers(engine_headers, subdir : 'gransim')
pkg = import('pkgconfig')
pkg.generate(engine_both.get_shared_lib(),
  name : 'gransim',
  filebase : 'gransim',
  description : 'Event-driven simulation of shaken granular layers (libgranengine)',
  subdirs : 'gransim',
  libraries_private : [m_dep])
