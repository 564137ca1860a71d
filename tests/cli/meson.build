# Command-line tests: bad input, reproducibility, kill -9, overwrite refusal.
test('gransim-cli', find_program('test_gransim.sh'), args : [gransim_exe],
  suite : 'cli', timeout : 120, is_parallel : false)
