# tests/formats/: readers and writers of motion-capture files (suite 'formats').
formats_tests = {
  'formats_csv' : 'test_csv.c',
  'formats_htr' : 'test_htr.c',
  'formats_gtr' : 'test_gtr.c',
  'formats_bvh' : 'test_bvh.c',
  'formats_trc' : 'test_trc.c',
  'formats_kin' : 'test_kin.c',
  'formats_skeleton_grammar' : 'test_skeleton_grammar.c',
}
foreach name, src : formats_tests
  exe = executable('test_' + name, src,
    include_directories : [root_inc, build_inc],
    dependencies : [formats_dep, m_dep])
  test(name, exe, suite : ['formats'], env : test_env, timeout : 60)
  if name != 'formats_kin'
    # BVH's AVX2 forward kinematics off (MOCAP_SIMD=off): the scalar path gives the same answers
    test(name + '_scalar', exe, suite : ['formats'], env : test_env_scalar, timeout : 60)
  endif
endforeach

test_bad_exe = executable('test_formats_bad', 'test_bad.c',
  include_directories : [root_inc, build_inc],
  dependencies : [formats_dep, m_dep])
test('formats_bad', test_bad_exe, args : [meson.current_source_dir() / 'bad'],
  suite : ['formats'], env : test_env, timeout : 60)
test('formats_bad_scalar', test_bad_exe, args : [meson.current_source_dir() / 'bad'],
  suite : ['formats'], env : test_env_scalar, timeout : 60)

test_real_exe = executable('test_formats_real', 'test_real.c',
  include_directories : [root_inc, build_inc],
  dependencies : [formats_dep, m_dep])
test('formats_real', test_real_exe, args : [meson.current_source_dir() / 'ref'],
  suite : ['formats'], env : test_env, timeout : 120)
test('formats_real_scalar', test_real_exe, args : [meson.current_source_dir() / 'ref'],
  suite : ['formats'], env : test_env_scalar, timeout : 120)

test_c3d_exe = executable('test_formats_c3d', 'test_c3d.c',
  include_directories : [root_inc, build_inc],
  dependencies : [formats_dep, m_dep])
test('formats_c3d', test_c3d_exe, args : [meson.current_source_dir() / 'c3d'],
  suite : ['formats'], env : test_env, timeout : 60)

if client_exes.has_key('mocap-convert')
  test('formats_convert', find_program('sh'),
    args : [meson.current_source_dir() / 'test_convert.sh', client_exes['mocap-convert'],
            meson.current_source_dir()],
    suite : ['formats'], env : test_env, timeout : 60)
endif

test_mutate_exe = executable('test_formats_mutate', 'test_mutate.c',
  include_directories : [root_inc, build_inc],
  dependencies : [formats_dep, m_dep])
test('formats_mutate', test_mutate_exe, args : [meson.current_source_dir()],
  suite : ['formats'], env : test_env, timeout : 300)
test('formats_mutate_scalar', test_mutate_exe, args : [meson.current_source_dir()],
  suite : ['formats'], env : test_env_scalar, timeout : 300)

# Real files: direct vs via marker CSV through the engine; jab.HTR stands on the floor.
if python3.found() and client_exes.has_key('mocap-convert') and client_exes.has_key('mocap-clean')
  test('formats_bounded_line', python3,
    args : [meson.current_source_dir() / 'check_bounded.py', client_exes['mocap-convert']],
    suite : ['formats'], env : test_env, timeout : 180, is_parallel : false,
    depends : [client_exes['mocap-convert']])
  test('formats_roundtrip_engine', python3,
    args : [meson.current_source_dir() / 'check_roundtrip.py', client_exes['mocap-convert'],
            client_exes['mocap-clean']],
    suite : ['formats'], env : test_env, timeout : 180,
    depends : [client_exes['mocap-convert'], client_exes['mocap-clean']])
endif

test_outfile_exe = executable('test_formats_outfile', 'test_outfile.c',
  include_directories : [root_inc, build_inc],
  dependencies : [formats_dep])
test('formats_outfile', test_outfile_exe, suite : ['formats'], env : test_env)

# XDF (LabRecorder): every value ../shared/data/xdf/README.md states, clock sync, dejitter.
test_xdf_exe = executable('test_formats_xdf', 'test_xdf.c',
  include_directories : [root_inc, build_inc],
  dependencies : [formats_dep, m_dep])
test('formats_xdf', test_xdf_exe, suite : ['formats'], env : test_env, timeout : 60)
test_xdf_mocap_exe = executable('test_formats_xdf_mocap', 'test_xdf_mocap.c',
  include_directories : [root_inc, build_inc],
  dependencies : [formats_dep, m_dep])
test('formats_xdf_mocap', test_xdf_mocap_exe, args : [meson.current_source_dir() / 'xdf'],
  suite : ['formats'], env : test_env, timeout : 60)

# mocap-clean's C3D and TRC writers read back on every real file, the XDF fixture and synthetic
# recordings (float32 / printed precision), C3D analog and events passed through.
if python3.found() and client_exes.has_key('mocap-convert') and client_exes.has_key('mocap-clean') and client_exes.has_key('mocap-synth')
  test('formats_writers_readback', python3,
    args : [meson.current_source_dir() / 'check_writers.py', client_exes['mocap-clean'],
            client_exes['mocap-convert'], client_exes['mocap-synth'],
            meson.current_source_dir() / 'xdf'],
    suite : ['formats'], env : test_env, timeout : 300,
    depends : [client_exes['mocap-convert'], client_exes['mocap-clean'], client_exes['mocap-synth']])
endif
test_c3d_write_exe = executable('test_formats_c3d_write', 'test_c3d_write.c',
  include_directories : [root_inc, build_inc],
  dependencies : [formats_dep, m_dep])
test('formats_c3d_write', test_c3d_write_exe, suite : ['formats'], env : test_env)

# --units where the file declares none (shared BVH, a synthetic recording in each unit), the
# XDF --info stream list, and convert -o .ndjson == mocap-feed --dry-run.
if python3.found() and client_exes.has_key('mocap-convert') and client_exes.has_key('mocap-clean') and client_exes.has_key('mocap-feed') and client_exes.has_key('mocap-synth')
  test('formats_units_xdf', python3,
    args : [meson.current_source_dir() / 'check_units_xdf.py', client_exes['mocap-convert'],
            client_exes['mocap-clean'], client_exes['mocap-feed'], client_exes['mocap-synth'],
            meson.current_source_dir() / 'xdf'],
    suite : ['formats'], env : test_env, timeout : 180,
    depends : [client_exes['mocap-convert'], client_exes['mocap-clean'], client_exes['mocap-feed'],
               client_exes['mocap-synth']])
endif

# Not a test: a fingerprint of every reader's output per file (pos_hash.c), diffed between two
# builds to show that a refactoring changed no bit.
executable('pos_hash', 'pos_hash.c',
  include_directories : [root_inc, build_inc],
  dependencies : [formats_dep, m_dep])
