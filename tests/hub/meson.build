# tests/hub/: mocap-hub in front of three real mocapd on ipc:// endpoints in a temp dir (issue 19).
hub_depends = [mocapd_exe, mocap_hub_exe]
foreach n, e : client_exes
  hub_depends += e
endforeach
hub_tests = {
  'hub-identity' : ['test_hub_identity.py', 300],
  'hub-failover' : ['test_hub_failover.py', 300],
  'hub-cli' : ['test_hub_cli.py', 120],
  'hub-security' : ['test_hub_security.py', 300],
}
foreach name, t : hub_tests
  if fs.exists(t[0]) and python3.found()
    test(name, python3, args : [meson.current_source_dir() / t[0]],
      suite : ['hub'], env : test_env, timeout : t[1], depends : hub_depends)
  endif
endforeach
