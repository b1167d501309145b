# tests/sdft/: sliding DFT bank. Reference vectors rfft_vectors.txt come from gen_vectors.py
# (/usr/bin/python3, numpy/scipy); the C tests only read them (no scipy at run time).
sdft_test_deps = [dsp_dep, m_dep, fftw_dep]

test_sdft_exe = executable('test_sdft', 'test_sdft.c',
  include_directories : [root_inc, build_inc], dependencies : sdft_test_deps)
test('sdft', test_sdft_exe, suite : ['sdft'], env : test_env, timeout : 120)

test_sdft_band_exe = executable('test_sdft_band', 'test_sdft_band.c',
  include_directories : [root_inc, build_inc], dependencies : sdft_test_deps)
test('sdft_band', test_sdft_band_exe, suite : ['sdft'], env : test_env, timeout : 120)

test_sdft_long_exe = executable('test_sdft_long', 'test_sdft_long.c',
  include_directories : [root_inc, build_inc], dependencies : sdft_test_deps)
# 1e7 samples in the normal suite; 1e8 in 'slow' (excluded by the default test setup). Under the
# sanitizers 1e6: the same code paths (re-anchoring every 16N and 64N happens thousands of times),
# while the drift over 1e7 is the plain build's to show (74 s of CI under ASan otherwise).
if get_option('b_sanitize') == 'none'
  test('sdft_long_1e7', test_sdft_long_exe, args : ['10000000'], suite : ['sdft'],
    env : test_env, timeout : 300)
else
  test('sdft_long_1e6', test_sdft_long_exe, args : ['1000000'], suite : ['sdft'],
    env : test_env, timeout : 300)
endif
test('sdft_long_1e8', test_sdft_long_exe, args : ['100000000'], suite : ['slow'],
  env : test_env, timeout : 1800)
