# bench/filter/: Butterworth design and SOS cascade timings (`meson test --benchmark --suite filter`).
bench_filter_exe = executable('bench_filter', 'bench_filter.c',
  include_directories : root_inc, dependencies : [dsp_dep, m_dep])
benchmark('filter', bench_filter_exe, suite : ['filter'], timeout : 120)
