# tests/spikes/: the Hampel spike stage (config "spikes") against the numpy reference.
if python3.found() and client_exes.has_key('mocap-clean') and client_exes.has_key('mocap-synth')
  test('spikes', python3,
    args : [files('test_spikes.py'), client_exes['mocap-synth'], client_exes['mocap-clean']],
    suite : ['spikes'], env : test_env, timeout : 600,
    depends : [client_exes['mocap-clean'], client_exes['mocap-synth']])
endif
