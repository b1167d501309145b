# dsp/: pure signal processing (no sockets, no JSON, no logging).
fs = import('fs')
dsp_sources = []
foreach f : ['butter.c', 'sos.c', 'sdft.c', 'classes.c', 'gapfill.c', 'settle.c', 'deriv.c',
             'engine.c', 'engine_run.c', 'perlin.c', 'profile.c', 'fftclean.c', 'fftsettle.c',
             'residual.c', 'suggest.c', 'hampel.c']
  if fs.exists(f)
    dsp_sources += files(f)
  endif
endforeach
dsp_lib = static_library('mocap_dsp', dsp_sources,
  include_directories : root_inc,
  dependencies : [m_dep, fftw_dep, thread_dep])
dsp_dep = declare_dependency(link_with : dsp_lib, include_directories : root_inc,
  dependencies : [m_dep, fftw_dep, thread_dep])
