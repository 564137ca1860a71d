# The programs users type. Each block belongs to one program.
gs_defs = ['-DGS_SOURCE_ROOT="@0@"'.format(meson.project_source_root()),
  '-DGS_DATADIR="@0@"'.format(get_option('prefix') / get_option('datadir') / 'gransim')]
gransim_exe = executable('gransim', 'gransim.c', 'progress.c',
  c_args : gs_defs, dependencies : engine_dep, install : true)

# plot.c: small cairo line/scatter plots, PNG out (granball, granstat).
cairo_dep = dependency('cairo', required : false)
if fs.exists('granball.c') and cairo_dep.found()
  plot_lib = static_library('granplot', 'plot.c', dependencies : [cairo_dep, m_dep])
  plot_dep = declare_dependency(link_with : plot_lib, include_directories : include_directories('.'),
    dependencies : [cairo_dep, m_dep])
  granball_exe = executable('granball', 'granball.c',
    dependencies : [engine_dep, plot_dep], install : true)
endif

if get_option('render') and fs.exists('granrender.c')
  granrender_exe = executable('granrender', 'granrender.c', 'progress.c',
    dependencies : [engine_dep, render_dep], install : true)
endif
