# bench/proto/: encoder speed (JSON numbers, frame messages) against snprintf and jansson.
bench_encode = executable('bench_proto_encode', 'bench_encode.c',
  include_directories : [root_inc, build_inc],
  dependencies : [proto_dep, dsp_dep, jansson_dep, m_dep])
benchmark('proto_encode', bench_encode, timeout : 120)
