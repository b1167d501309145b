# bench/web/: the dashboard's drawing rate in headless chromium (report and live), 58 markers.
node_bench = find_program('node', required : false)
bench_web_deps = [mocapd_exe]
foreach n, e : client_exes
  bench_web_deps += e
endforeach
if node_bench.found() and fs.exists('bench_draw.mjs')
  benchmark('web-draw', node_bench, args : [meson.current_source_dir() / 'bench_draw.mjs'],
    env : test_env, timeout : 300, depends : bench_web_deps)
endif
# the bridge under load (ten tabs): update rates and the daemon's latency against one tab
if node_bench.found() and fs.exists('bench_load.mjs')
  benchmark('web-load', node_bench, args : [meson.current_source_dir() / 'bench_load.mjs'],
    env : test_env, timeout : 600, depends : bench_web_deps)
endif
# panel (i), the body in 3D: redraws per second with 83 markers in the live page
if node_bench.found() and fs.exists('bench_body.mjs')
  benchmark('web-body', node_bench, args : [meson.current_source_dir() / 'bench_body.mjs'],
    env : test_env, timeout : 300, depends : bench_web_deps)
endif
