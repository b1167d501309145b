# bench/daemon/: live-pipeline benchmarks (issue 4): feeder(s) -> mocapd -> subscriber on loopback
# TCP, side by side with a relay baseline (bench_relay) and the Python baseline
# (bench/reference_daemon.py); run_daemon.py drives them and prints the tables.
bench_feeder = executable('bench_feeder', 'feeder.c',
  include_directories : [root_inc, build_inc],
  dependencies : [proto_dep, zmq_dep, m_dep])
bench_sub = executable('bench_sub', 'sub.c',
  include_directories : [root_inc, build_inc],
  dependencies : [zmq_dep, m_dep])
bench_relay = executable('bench_relay', 'relay.c',
  include_directories : [root_inc, build_inc],
  dependencies : [proto_dep, dsp_dep, jansson_dep, zmq_dep, m_dep])

if python3.found()
  bench_daemon_args = [files('run_daemon.py'),
    '--mocapd', mocapd_exe, '--feeder', bench_feeder, '--sub', bench_sub,
    '--relay', bench_relay, '--reference', files('../reference_daemon.py')]
  benchmark('daemon-throughput', python3, args : bench_daemon_args + ['throughput'],
    timeout : 600)
  benchmark('daemon-latency', python3, args : bench_daemon_args + ['latency'], timeout : 300)
  benchmark('daemon-soak', python3, args : bench_daemon_args + ['soak'], timeout : 900)
  benchmark('daemon-curve', python3, args : bench_daemon_args + ['curve'], timeout : 600)
endif
