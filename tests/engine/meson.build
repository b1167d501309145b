test_engine_exe = executable('test_engine', 'test_engine.c',
  include_directories : root_inc, dependencies : [dsp_dep, m_dep])
test('engine', test_engine_exe, suite : ['engine'], env : test_env, timeout : 120)
test_gaps_exe = executable('test_gaps', 'test_gaps.c',
  include_directories : root_inc, dependencies : [dsp_dep, m_dep])
test('engine-gaps-bands', test_gaps_exe, suite : ['engine'], env : test_env, timeout : 120)
test_fftsettle_exe = executable('test_fftsettle', 'test_fftsettle.c',
  include_directories : root_inc, dependencies : [dsp_dep, m_dep])
test('engine-fftsettle', test_fftsettle_exe, suite : ['engine'], env : test_env, timeout : 120)
