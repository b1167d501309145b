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
foreach d : ['filter', 'sdft', 'proto', 'engine', 'formats', 'cli', 'daemon', 'elan', 'enliven', 'web']
  if fs.exists(d / 'meson.build')
    subdir(d)
  endif
endforeach
