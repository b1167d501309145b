# tests/web/: mocap-web and the HTML report. The C unit test needs nothing else; the browser
# tests need node, Debian's chromium and playwright-core (npm ci into tests/web/node_modules on
# first run, from package-lock.json). Without node, chromium, npm or mocap-web they FAIL naming
# the Debian package to install (tools/deps.sh installs them all): the suite never quietly shrinks.
test('web-client', executable('test_web_client', 'test_web_client.c',
    meson.project_source_root() / 'client' / 'web' / 'web_client.c',
    include_directories : [root_inc, build_inc], dependencies : [jansson_dep]),
  suite : ['web'], env : test_env, timeout : 30)

# Cross-site WebSocket hijacking: Origin checked before the upgrade (no browser needed).
if python3.found() and client_exes.has_key('mocap-web')
  test('web-origin', python3, args : [meson.current_source_dir() / 'test_origin.py',
    client_exes['mocap-web']], suite : ['web'], env : test_env, timeout : 120)
endif

# CURVE end to end: mocap-feed (feed key) -> mocapd -> mocap-web (read key) -> a WebSocket; a
# wrong key or server key gets nothing and one stderr line (no browser needed).
if python3.found() and client_exes.has_key('mocap-web')
  test('web-curve', python3, args : [meson.current_source_dir() / 'test_web_curve.py',
    client_exes['mocap-web'], client_exes['mocap-feed'], client_exes['mocap-ctl']],
    suite : ['web'], env : test_env, timeout : 180, depends : [mocapd_exe])
endif

node = find_program('node', required : false)
web_tests = {
  'web-dashboard' : 'test_dashboard.mjs',
  'web-report' : 'test_report.mjs',
  'web-load' : 'test_load.mjs',
  'web-badinput' : 'test_badinput.mjs',
  'web-suggest' : 'test_suggest.mjs',
  'web-body3d' : 'test_body3d.mjs',
}
web_deps = [mocapd_exe]
foreach n, e : client_exes
  web_deps += e
endforeach
# web-load opens ten browser pages: minutes on a host loaded by other work
foreach name, script : web_tests
  if node.found() and fs.exists(script)
    test(name, node, args : [meson.current_source_dir() / script],
      suite : ['web'], env : test_env, timeout : name == 'web-load' ? 600 : 240, depends : web_deps, is_parallel : false)
  elif fs.exists(script)
    test(name, find_program('sh'), args : ['-c', 'echo "FAIL ' + name + ': node not found: apt-get install nodejs npm (tools/deps.sh)"; exit 1'],
      suite : ['web'])
  endif
endforeach
