# bench/overload/: issue 17 point 4 — stuck subscribers beside a full-speed load, and a hostile
# feeder at the limits (max_streams x max_markers, maximum-size messages) beside a normal stream.
# Uses bench/daemon's feeder and subscriber.
if python3.found()
  overload_args = [files('run_overload.py'), '--mocapd', mocapd_exe, '--feeder', bench_feeder,
    '--sub', bench_sub]
  benchmark('overload-stuck', python3, args : overload_args + ['stuck'], timeout : 900)
  benchmark('overload-hostile', python3, args : overload_args + ['hostile'], timeout : 900)
endif
