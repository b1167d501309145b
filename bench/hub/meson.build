# bench/hub/: what mocap-hub adds (issue 19): per-frame added latency and throughput, the direct
# and the hub path side by side in one run (bench/daemon's feeder and subscriber).
# bare_proxy: libzmq's zmq_proxy alone, with the hub's socket options -- the floor the hub's
# added latency is compared with, in the same run.
bench_bare_proxy = executable('bare_proxy', 'bare_proxy.c', dependencies : [zmq_dep])
if python3.found()
  bench_hub_args = [files('run_hub.py'), '--mocapd', mocapd_exe, '--hub', mocap_hub_exe,
    '--feeder', bench_feeder, '--sub', bench_sub]
  benchmark('hub-latency', python3, args : bench_hub_args + ['--proxy', bench_bare_proxy,
    'latency'], timeout : 300)
  benchmark('hub-throughput', python3, args : bench_hub_args + ['throughput'], timeout : 900)
endif
