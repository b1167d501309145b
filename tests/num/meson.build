# tests/num/: the ground-floor number module against strtod (bit for bit).
test_fastfloat_exe = executable('test_num_fastfloat', 'test_fastfloat.c',
  include_directories : [root_inc, build_inc],
  dependencies : [num_dep, m_dep])
test('num_fastfloat', test_fastfloat_exe, suite : ['num', 'formats'], env : test_env, timeout : 120)
