test_engine_exe = executable('test_engine', 'test_engine.c',
  include_directories : root_inc, dependencies : [dsp_dep, m_dep])
test('engine', test_engine_exe, suite : ['engine'], env : test_env, timeout : 120)
test_gaps_exe = executable('test_gaps', 'test_gaps.c',
  include_directories : root_inc, dependencies : [dsp_dep, m_dep])
test('engine-gaps-bands', test_gaps_exe, suite : ['engine'], env : test_env, timeout : 120)
# The settled tier against scipy's sosfiltfilt over the whole grid of issue 15 (edges, clips,
# gap-split runs, cut-off change, settled_cutoff_hz): the script holds the reference.
settled_dump_exe = executable('settled_dump', 'settled_dump.c',
  include_directories : root_inc, dependencies : [dsp_dep, m_dep])
if python3.found()
  test('engine-settled-grid', python3,
    args : [files('check_settled_grid.py'), settled_dump_exe],
    suite : ['engine'], env : test_env, timeout : 300)
endif
test_fftsettle_exe = executable('test_fftsettle', 'test_fftsettle.c',
  include_directories : root_inc, dependencies : [dsp_dep, m_dep])
test('engine-fftsettle', test_fftsettle_exe, suite : ['engine'], env : test_env, timeout : 120)
