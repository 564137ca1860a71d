# granstat (tools/granstat.c, analysis/stat_*.c) on synthetic stores with known
# answers. Suite 'stat': meson test -C build --suite stat (about a second).
if is_variable('granstat_exe')
  test_stat_exe = executable('test_stat', 'test_stat.c',
    dependencies : [analysis_dep, testutil_dep, cmocka_dep, hdf5_dep, m_dep])
  test('granstat', test_stat_exe, args : [granstat_exe], suite : 'stat',
    timeout : 120, depends : granstat_exe)
endif
