# tests/: each area has its own folder and meson.build; reference vectors sit beside the script
# that generated them.
fs = import('fs')
test_env = environment()
test_env.set('MOCAP_SOURCE_ROOT', meson.project_source_root())
test_env.set('MOCAP_BUILD_ROOT', meson.project_build_root())
test_env.set('MOCAP_SHARED', meson.project_source_root() / '..' / 'shared')
test_env.set('MOCAP_SANITIZE', get_option('b_sanitize'))
test_env.set('UBSAN_OPTIONS', 'print_stacktrace=1:halt_on_error=1')
test_env.set('ASAN_OPTIONS', 'detect_leaks=1:abort_on_error=0')
# The same, with the text readers' vector row parser (formats/numrow.c) switched off: the reader
# tests run both ways so the scalar paths stay tested on machines with AVX2.
test_env_scalar = environment()
test_env_scalar.set('MOCAP_SOURCE_ROOT', meson.project_source_root())
test_env_scalar.set('MOCAP_BUILD_ROOT', meson.project_build_root())
test_env_scalar.set('MOCAP_SHARED', meson.project_source_root() / '..' / 'shared')
test_env_scalar.set('MOCAP_SANITIZE', get_option('b_sanitize'))
test_env_scalar.set('UBSAN_OPTIONS', 'print_stacktrace=1:halt_on_error=1')
test_env_scalar.set('ASAN_OPTIONS', 'detect_leaks=1:abort_on_error=0')
test_env_scalar.set('MOCAP_NUMROW', 'off')
foreach d : ['filter', 'sdft', 'proto', 'engine', 'formats', 'cli', 'daemon', 'elan', 'enliven', 'web']
  if fs.exists(d / 'meson.build')
    subdir(d)
  endif
endforeach
