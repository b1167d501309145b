# bench/sdft/: dsp_sdft_push vs the naive per-hop FFT route (run: meson test -C <build> --benchmark).
bench_sdft_exe = executable('bench_sdft', 'bench_sdft.c',
  include_directories : [root_inc, build_inc], dependencies : [dsp_dep, m_dep, fftw_dep])
benchmark('sdft', bench_sdft_exe, timeout : 300)
