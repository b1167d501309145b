# tests/cli/: the command-line tools end to end.
if python3.found() and client_exes.has_key('mocap-clean')
  test('clean-bad-input', python3,
    args : [meson.current_source_dir() / 'check_bad.py', client_exes['mocap-clean']],
    suite : ['cli'], env : test_env, timeout : 120, depends : client_exes['mocap-clean'])
  if client_exes.has_key('mocap-synth')
    test('clean-end-to-end', python3,
      args : [meson.current_source_dir() / 'check_clean.py', client_exes['mocap-synth'],
              client_exes['mocap-clean'], meson.project_source_root() / 'proto' / 'schema'],
      suite : ['cli'], env : test_env, timeout : 300,
      depends : [client_exes['mocap-clean'], client_exes['mocap-synth']])
  endif
endif

# mocap-synth's own tests live in tests/cli/synth/ (owner: synth). Keep this block.
if fs.exists('synth' / 'meson.build')
  subdir('synth')
endif
