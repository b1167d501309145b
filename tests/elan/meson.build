# tests/elan/: mocap-clean --elan against ELAN's time-series CSV rules and tsconf structure.
if python3.found() and client_exes.has_key('mocap-clean') and client_exes.has_key('mocap-synth')
  test('elan-export', python3,
    args : [meson.current_source_dir() / 'check_elan.py', client_exes['mocap-synth'],
            client_exes['mocap-clean']],
    suite : ['formats', 'cli'], env : test_env, timeout : 120,
    depends : [client_exes['mocap-clean'], client_exes['mocap-synth']])
endif
