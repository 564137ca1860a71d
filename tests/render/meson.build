# Render tests (suite 'render'): fields_ units, pictures of synthetic files
# with known answers, MP4/PNG read-back, and granrender's command line.
test_fields_exe = executable('test_fields', 'test_fields.c',
  dependencies : [engine_dep, cmocka_dep])
test('fields', test_fields_exe, suite : 'render', timeout : 30)

render_test_helpers = static_library('rendertesthelp', 'mksim.c', 'avcheck.c',
  dependencies : [engine_dep, render_dep])
render_test_help_dep = declare_dependency(link_with : render_test_helpers,
  include_directories : include_directories('.'))

test_render_exe = executable('test_render', 'test_render.c',
  dependencies : [render_dep, render_test_help_dep, testutil_dep, cmocka_dep])
test('render', test_render_exe, suite : 'render', timeout : 120,
  workdir : meson.current_build_dir())

if is_variable('granrender_exe')
  ffmpeg_prog = find_program('ffmpeg', required : false)
  ffprobe_prog = find_program('ffprobe', required : false)
  # optional: a headless browser must play the MP4 (apt-get install chromium)
  chromium_prog = find_program('chromium', 'chromium-browser', required : false)
  test_render_cli_exe = executable('test_render_cli', 'test_render_cli.c',
    dependencies : [render_dep, render_test_help_dep, testutil_dep, cmocka_dep])
  test('render-cli', test_render_cli_exe, suite : 'render', timeout : 120,
    workdir : meson.current_build_dir(),
    args : [granrender_exe.full_path(),
      ffprobe_prog.found() ? ffprobe_prog.full_path() : '',
      ffmpeg_prog.found() ? ffmpeg_prog.full_path() : '',
      chromium_prog.found() ? chromium_prog.full_path() : ''],
    depends : granrender_exe)
endif

# Benchmark (meson test --benchmark --suite render, or ninja benchmark):
# frames per second per view at 1024 x 1024, 1e4 and 1e5 grains.
bench_render_exe = executable('bench_render', '../bench/bench_render.c',
  dependencies : [render_dep, render_test_help_dep])
benchmark('render', bench_render_exe, suite : 'render', timeout : 1800,
  workdir : meson.current_build_dir())

# What a figure for a paper needs (axes, layouts at the panels' aspects,
# contrast, no cell blocks), measured on synthetic files (test_figure.c).
test_figure_exe = executable('test_figure', 'test_figure.c',
  dependencies : [render_dep, render_test_help_dep, testutil_dep, cmocka_dep])
test('figure', test_figure_exe, suite : 'render', timeout : 120,
  workdir : meson.current_build_dir())

# --help prints the usage and runs nothing (it used to start the benchmark)
test('bench-render-help', bench_render_exe, args : ['--help'], suite : ['render', 'reliability'],
  timeout : 10)
