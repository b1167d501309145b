# tests/filter/: Butterworth design and the SOS cascade against scipy reference vectors
# (vectors/ written by gen_filter_vectors.py; the tests need no scipy at run time).
filter_tests = {
  'butter' : 'test_butter.c',
  'sos' : 'test_sos.c',
  'fftclean' : 'test_fftclean.c',
}
foreach name, src : filter_tests
  exe = executable('test_filter_' + name, src,
    include_directories : [root_inc, build_inc],
    dependencies : [dsp_dep, m_dep])
  test('filter_' + name, exe, suite : ['filter'], env : test_env, timeout : 120)
endforeach

# Regenerating the vectors needs scipy (Debian's /usr/bin/python3), so it sits in the 'slow'
# suite only (not 'filter'), which the default setup leaves out: `meson test --suite slow`.
if python3.found()
  test('filter_vectors_fresh', python3,
    args : [files('gen_filter_vectors.py'), '--check',
            meson.current_build_dir() / 'vectors-fresh'],
    suite : ['slow'], env : test_env, timeout : 120)
  test('filter_fftclean_vectors_fresh', python3,
    args : [files('gen_fftclean_vectors.py'), '--check',
            meson.current_build_dir() / 'vectors-fresh'],
    suite : ['slow'], env : test_env, timeout : 120)
endif
