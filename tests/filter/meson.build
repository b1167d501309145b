# tests/filter/: Butterworth design and the SOS cascade against scipy reference vectors
# (vectors/ written by gen_filter_vectors.py; the tests need no scipy at run time).
filter_tests = {
  'butter' : 'test_butter.c',
  'sos' : 'test_sos.c',
}
foreach name, src : filter_tests
  exe = executable('test_filter_' + name, src,
    include_directories : [root_inc, build_inc],
    dependencies : [dsp_dep, m_dep])
  test('filter_' + name, exe, suite : ['filter'], env : test_env, timeout : 60)
endforeach
