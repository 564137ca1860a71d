cmocka_dep = dependency('cmocka')
subdir('engine')
subdir('cli')
if get_option('render') and fs.is_dir('render') and fs.exists('render/meson.build')
  subdir('render')
endif
if fs.exists('ball/meson.build')
  subdir('ball')
endif
subdir('bench')
