# tests/cli/synth/: mocap-synth (the synthetic-recording generator). Owner: synth.
src_root = meson.project_source_root()
synth_dir = src_root / 'client' / 'synth'
synth_lib_srcs = files(synth_dir / 'synth_skel.c', synth_dir / 'synth_gen.c', synth_dir / 'synth_out.c')
synth_test_args = fs.exists(src_root / 'dsp' / 'classes.c') ? ['-DHAVE_DSP_CLASSES'] : []
synth_inc = [root_inc, build_inc, include_directories('../..')]

exe = executable('test_synth_fmt', ['test_synth_fmt.c'] + synth_lib_srcs,
  include_directories : synth_inc, dependencies : [m_dep])
test('synth_fmt', exe, suite : ['cli', 'synth'], env : test_env, timeout : 60)

exe = executable('test_synth_truth', ['test_synth_truth.c'] + synth_lib_srcs,
  c_args : synth_test_args, include_directories : synth_inc,
  dependencies : [dsp_dep, fftw_dep, m_dep])
test('synth_truth', exe, suite : ['cli', 'synth'], env : test_env, timeout : 120)

if 'mocap-synth' in client_exes and python3.found()
  synth_exe = client_exes['mocap-synth']
  test('synth_cli', python3, args : [files('test_synth_cli.py'), synth_exe, meson.project_version()],
    depends : synth_exe, suite : ['cli', 'synth'], env : test_env, timeout : 120)
  test('synth_htr', python3, args : [files('test_synth_htr.py'), synth_exe],
    depends : synth_exe, suite : ['cli', 'synth'], env : test_env, timeout : 120)
  test('synth_htr_surface', python3, args : [files('test_synth_htr.py'), synth_exe, '--markers', '70'],
    depends : synth_exe, suite : ['cli', 'synth'], env : test_env, timeout : 120)
  if 'mocap-convert' in client_exes
    test('synth_htr_reader', python3,
      args : [files('test_synth_htr.py'), synth_exe, '--convert', client_exes['mocap-convert'],
              '--markers', '44'],
      depends : [synth_exe, client_exes['mocap-convert']], suite : ['cli', 'synth'], env : test_env,
      timeout : 120)
  endif
endif

# The benchmark baseline bench/reference_clean.py must compute what mocap-clean computes.
if 'mocap-synth' in client_exes and 'mocap-clean' in client_exes and python3.found()
  test('synth_reference', python3,
    args : [files('test_synth_reference.py'), client_exes['mocap-synth'], client_exes['mocap-clean'],
            src_root / 'bench' / 'reference_clean.py'],
    depends : [client_exes['mocap-synth'], client_exes['mocap-clean']],
    suite : ['cli', 'synth'], env : test_env, timeout : 300)
endif
