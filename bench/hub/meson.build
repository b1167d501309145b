# bench/hub/: what mocap-hub adds (issue 19): per-frame added latency and throughput, the direct
# and the hub path side by side in one run (bench/daemon's feeder and subscriber).
if python3.found()
  bench_hub_args = [files('run_hub.py'), '--mocapd', mocapd_exe, '--hub', mocap_hub_exe,
    '--feeder', bench_feeder, '--sub', bench_sub]
  benchmark('hub-latency', python3, args : bench_hub_args + ['latency'], timeout : 300)
  benchmark('hub-throughput', python3, args : bench_hub_args + ['throughput'], timeout : 900)
endif
