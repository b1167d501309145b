# bench/clients/: throughput of mocap-feed alone and of feed -> mocapd -> mocap-sub (owner: clients).
if python3.found() and client_exes.has_key('mocap-feed') and client_exes.has_key('mocap-sub')
  benchmark('live-pipeline', python3, args : [meson.current_source_dir() / 'bench_live.py'],
    env : test_env, timeout : 900,
    depends : [mocapd_exe, client_exes['mocap-feed'], client_exes['mocap-sub'],
               client_exes['mocap-synth'], client_exes['mocap-ctl']])
endif
