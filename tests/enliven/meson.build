# tests/enliven: Perlin band noise, the region-2 profile, BVH/HTR animation round trip, and the
# mocap-enliven tool end to end (profile recovery, apply, spectrum through mocap-clean).
foreach t : ['test_perlin', 'test_profile', 'test_anim']
  exe = executable(t, t + '.c',
    include_directories : [root_inc, build_inc],
    dependencies : [dsp_dep, formats_dep, m_dep])
  test(t, exe, suite : ['enliven'], env : test_env, timeout : 120)
endforeach
if python3.found() and 'mocap-enliven' in client_exes and 'mocap-synth' in client_exes
  test('enliven_cli', python3,
    args : [files('test_enliven_cli.py'), client_exes['mocap-enliven'],
            client_exes['mocap-synth'], client_exes['mocap-clean']],
    suite : ['enliven'], env : test_env, timeout : 300)
endif
if python3.found() and 'mocap-enliven' in client_exes and 'mocap-synth' in client_exes
  test('enliven_live', python3,
    args : [files('test_enliven_live.py'), client_exes['mocap-enliven'], client_exes['mocap-synth']],
    suite : ['enliven'], env : test_env, timeout : 300)
endif
