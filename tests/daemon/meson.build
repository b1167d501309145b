# tests/daemon/: the real mocapd on ipc:// endpoints in temp dirs (python3-zmq).
daemon_tests = {
  'daemon-reject' : 'test_reject.py',
  'daemon-streams' : 'test_streams.py',
  'daemon-control' : 'test_control.py',
  'daemon-placement' : 'test_placement.py',
  'daemon-suggest' : 'test_suggest.py',
}
foreach name, script : daemon_tests
  if fs.exists(script) and python3.found()
    test(name, python3, args : [meson.current_source_dir() / script],
      suite : ['daemon'], env : test_env, timeout : 180, depends : mocapd_exe,
      is_parallel : true)
  endif
endforeach
