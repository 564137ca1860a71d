# Engine unit and physics-validation tests (cmocka). Each file states its
# tolerances and why.
engine_tests = {
  'calendar' : 60,
  'collide' : 60,
  'predict' : 120,
  'sim' : 300,
  'bed' : 120,
}
foreach name, timeout : engine_tests
  exe = executable('test_' + name, 'test_' + name + '.c',
    dependencies : [engine_dep, cmocka_dep])
  test(name, exe, suite : 'engine', timeout : timeout)
endforeach
