# client/: command-line tools. Each program is built when its main source exists.
fs = import('fs')
client_progs = {
  'mocap-clean' : ['clean.c', 'clean_out.c'],
  'mocap-synth' : ['synth.c', 'synth_skel.c', 'synth_gen.c', 'synth_out.c'],
  'mocap-convert' : ['convert.c'],
  'mocap-feed' : ['feed.c'],
  'mocap-sub' : ['sub.c', 'sub_out.c', 'sub_topics.c'],
  'mocap-ctl' : ['ctl.c'],
  'mocap-enliven' : ['enliven.c', 'enliven_profile.c'],
}
client_exes = {}
foreach name, srcs : client_progs
  if fs.exists(srcs[0])
    s = []
    foreach f : srcs
      if fs.exists(f)
        s += files(f)
      endif
    endforeach
    client_exes += {name : executable(name, s,
      include_directories : [root_inc, build_inc],
      dependencies : [proto_dep, formats_dep, dsp_dep, m_dep, zmq_dep, jansson_dep],
      install : true)}
  endif
endforeach
