# The single inelastic ball model (engine/ball.c) and granball (tools/granball.c).
# Suite 'ball': meson test -C build --suite ball. Each runs in about a second.
test_ball_exe = executable('test_ball', 'test_ball.c',
  dependencies : [engine_dep, cmocka_dep])
test('ball_model', test_ball_exe, suite : 'ball', timeout : 60)

if is_variable('granball_exe')
  test_granball_cli_exe = executable('test_granball_cli', 'test_granball_cli.c',
    dependencies : [cmocka_dep])
  test('granball_cli', test_granball_cli_exe, args : [granball_exe], suite : 'ball',
    timeout : 60, depends : granball_exe)
endif
