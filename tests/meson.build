cmocka_dep = dependency('cmocka')
# The tests' shared helpers (testutil.h): run a program and keep what it
# printed, read and compare files, fail with a library's message.
testutil_lib = static_library('testutil', 'testutil.c', dependencies : cmocka_dep)
testutil_dep = declare_dependency(link_with : testutil_lib,
  include_directories : include_directories('.'))
subdir('engine')
subdir('cli')
subdir('cluster')
if get_option('render')
  subdir('render')
  subdir('store')
endif
subdir('ball')
subdir('bench')
subdir('stiff')
subdir('stat')
subdir('physics')
subdir('install')
subdir('fuzz')

# The C sources follow .clang-format (tests/format.sh; skipped without clang-format or git).
test('format', find_program('format.sh'), args : [meson.project_source_root()],
     suite : 'house', timeout : 120)
