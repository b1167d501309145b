# bench/formats/: parse speed per format on large synthetic files made at run time.
bench_formats_exe = executable('bench_formats', 'bench_formats.c',
  include_directories : [root_inc, build_inc],
  dependencies : [formats_dep, dsp_dep, m_dep])
benchmark('formats_parse', bench_formats_exe, args : ['100000', '58'], timeout : 600)
