# Stiff and extreme cases not in tests/engine/test_sim.c (issue 5; a few seconds).
test_stiff_exe = executable('test_stiff', 'test_stiff.c', dependencies : [engine_dep, cmocka_dep])
test('stiff', test_stiff_exe, suite : 'stiff', timeout : 120)
