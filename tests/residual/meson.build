# tests/residual/: residual analysis (mocap-clean --suggest-cutoffs) against the numpy reference.
if python3.found() and client_exes.has_key('mocap-clean') and client_exes.has_key('mocap-synth') and client_exes.has_key('mocap-convert')
  test('residual', python3,
    args : [files('test_residual.py'), client_exes['mocap-synth'], client_exes['mocap-clean'],
            client_exes['mocap-convert']],
    suite : ['residual'], env : test_env, timeout : 600,
    depends : [client_exes['mocap-clean'], client_exes['mocap-synth'], client_exes['mocap-convert']])
endif
test('residual-unit', executable('test_residual_unit', 'test_residual_unit.c',
    include_directories : root_inc, dependencies : [dsp_dep, m_dep]),
  suite : ['residual'], env : test_env, timeout : 60)
