# tests/: each area has its own folder and meson.build; reference vectors sit beside the script
# that generated them.
fs = import('fs')
test_env_vars = {
  'MOCAP_SOURCE_ROOT' : meson.project_source_root(),
  'MOCAP_BUILD_ROOT' : meson.project_build_root(),
  'MOCAP_SHARED' : meson.project_source_root() / '..' / 'shared',
  'MOCAP_SANITIZE' : get_option('b_sanitize'),
  'UBSAN_OPTIONS' : 'print_stacktrace=1:halt_on_error=1',
  'ASAN_OPTIONS' : 'detect_leaks=1:abort_on_error=0',
}
test_env = environment(test_env_vars)
# The same, with the readers' vector path (BVH's AVX2 forward kinematics) switched off: the
# reader tests run both ways so the scalar path stays tested on machines with AVX2.
test_env_scalar = environment(test_env_vars)
test_env_scalar.set('MOCAP_SIMD', 'off')
foreach d : ['filter', 'sdft', 'proto', 'engine', 'num', 'formats', 'cli', 'layout', 'daemon', 'elan', 'enliven', 'web',
           'residual', 'spikes', 'fuzz', 'hub']
  if fs.exists(d / 'meson.build')
    subdir(d)
  endif
endforeach
