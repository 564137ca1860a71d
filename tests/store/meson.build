# tests/store: real gransim runs of a tiny scene: the store keeps only what
# the views need, granrender draws from it, gransim --movie renders in-situ
# with no store (suite render; it uses tests/render's helpers).
test_store_exe = executable('test_store', 'test_store.c',
  dependencies : [render_test_help_dep, testutil_dep, render_dep, hdf5_dep, cmocka_dep])
test('store', test_store_exe, suite : 'render', timeout : 120,
  workdir : meson.current_build_dir(),
  args : [gransim_exe.full_path(), granrender_exe.full_path()],
  depends : [gransim_exe, granrender_exe])
