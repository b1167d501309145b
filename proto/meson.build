# proto/: wire protocol encode/decode and the shared config file, used by daemon and clients.
fs = import('fs')
proto_sources = []
foreach f : ['jsonw.c', 'msg.c', 'streamenc.c', 'columns.c', 'config.c', 'decode.c', 'fastframe.c', 'suggest.c', 'seqgap.c', 'hrw.c', 'keys.c', 'endpoint.c', 'config_security.c', 'ctlreq.c']
  if fs.exists(f)
    proto_sources += files(f)
  endif
endforeach
proto_lib = static_library('mocap_proto', proto_sources,
  include_directories : root_inc,
  dependencies : [dsp_dep, num_dep, formats_dep, jansson_dep, m_dep])
proto_dep = declare_dependency(link_with : proto_lib, include_directories : root_inc,
  dependencies : [dsp_dep, num_dep, formats_dep, jansson_dep, m_dep])
install_data(fs.exists('PROTOCOL.md') ? 'PROTOCOL.md' : [], install_dir : get_option('datadir') / 'doc' / 'mocapd')
