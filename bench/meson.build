# bench/: benchmark() targets, run with `meson test -C build --benchmark` (never in the test suite).
fs = import('fs')
foreach d : ['sdft', 'engine', 'formats', 'filter', 'enliven', 'proto', 'daemon', 'clean', 'clients', 'web',
           'residual', 'hub', 'overload']
  if fs.exists(d / 'meson.build')
    subdir(d)
  endif
endforeach
