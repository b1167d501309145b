# tests/daemon/: the real mocapd on ipc:// endpoints in temp dirs (python3-zmq).
daemon_tests = {
  'daemon-reject' : 'test_reject.py',
  'daemon-streams' : 'test_streams.py',
  'daemon-control' : 'test_control.py',
  'daemon-placement' : 'test_placement.py',
  'daemon-bigframes' : 'test_bigframes.py',
  'daemon-units' : 'test_units.py',
  'daemon-suggest' : 'test_suggest.py',
  'daemon-restart' : 'test_restart.py',
  'daemon-sub-crash' : 'test_sub_crash.py',
  'daemon-security' : 'test_security.py',
  'daemon-security-reload' : 'test_security_reload.py',
  'daemon-stuck' : 'test_stuck.py',
}
foreach name, script : daemon_tests
  if fs.exists(script) and python3.found()
    test(name, python3, args : [meson.current_source_dir() / script],
      suite : ['daemon'], env : test_env, timeout : 600, depends : mocapd_exe,
      is_parallel : true)
  endif
endforeach

# Allocation failures injected into the real daemon (LD_PRELOAD shim). Not under ASan: its
# allocator cannot be interposed.
failalloc_lib = shared_library('failalloc', 'failalloc.c', dependencies : [zmq_dep],
  link_args : ['-ldl'], install : false, override_options : ['b_sanitize=none'])
if python3.found() and get_option('b_sanitize') == 'none'
  test('daemon-failalloc', python3, args : [meson.current_source_dir() / 'test_failalloc.py',
    failalloc_lib.full_path()], suite : ['daemon'], env : test_env, timeout : 600,
    depends : [mocapd_exe, failalloc_lib])
endif

# The frame-item pool of daemon/stream.c, alone (bounded, reused, falls back when empty).
test('daemon-witem-pool', executable('test_witem_pool', 'test_witem_pool.c',
  meson.project_source_root() / 'daemon/stream.c',
  include_directories : [root_inc, build_inc],
  dependencies : [proto_dep, jansson_dep, thread_dep, zmq_dep]),
  suite : ['daemon'])
