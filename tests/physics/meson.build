# Physics validation against the paper's regimes (granstat landings on short
# gransim runs). Suite 'physics': meson test -C build --suite physics (~25 CPU-s).
if is_variable('granstat_exe')
  test('regimes', find_program('test_regimes.sh'),
    args : [gransim_exe, granstat_exe, meson.project_source_root() / 'assets' / 'scenes'],
    suite : 'physics', timeout : 300, depends : [gransim_exe, granstat_exe])
endif
