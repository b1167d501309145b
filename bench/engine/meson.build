bench_engine_exe = executable('bench_engine', 'bench_engine.c',
  include_directories : root_inc, dependencies : [dsp_dep, m_dep])
benchmark('engine', bench_engine_exe, timeout : 600)
