# tests/num/: the ground-floor number module against strtod and a naive reference (bit for bit).
test_fastfloat_exe = executable('test_num_fastfloat', 'test_fastfloat.c',
  include_directories : [root_inc, build_inc],
  dependencies : [num_dep, m_dep])
test('num_fastfloat', test_fastfloat_exe, suite : ['num', 'formats'], env : test_env, timeout : 120)
# The same checks on the portable SWAR form of the inline parser (what non-SSE2 targets use).
test_fastfloat_swar_exe = executable('test_num_fastfloat_swar', 'test_fastfloat.c',
  include_directories : [root_inc, build_inc],
  c_args : ['-DNUM_FASTFLOAT_NO_SSE2'],
  dependencies : [num_dep, m_dep])
test('num_fastfloat_swar', test_fastfloat_swar_exe, suite : ['num', 'formats'], env : test_env,
  timeout : 120)

test_numrow_exe = executable('test_num_numrow', 'test_numrow.c',
  include_directories : [root_inc, build_inc],
  dependencies : [num_dep, m_dep])
test('num_numrow', test_numrow_exe, suite : ['num', 'formats'], env : test_env, timeout : 60)
test('num_numrow_off', test_numrow_exe, suite : ['num', 'formats'], env : test_env_scalar,
  timeout : 60)
