# bench/enliven/: avatar noise generator cost (run: meson test -C <build> --benchmark).
# Needs 'enliven' in the folder list of bench/meson.build (the lead's file).
bench_enliven_exe = executable('bench_enliven', 'bench_enliven.c',
  include_directories : [root_inc, build_inc], dependencies : [dsp_dep, m_dep])
benchmark('enliven', bench_enliven_exe, timeout : 300)
