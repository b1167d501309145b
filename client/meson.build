# client/: command-line tools. Each program is built when its main source exists.
fs = import('fs')
client_progs = {
  'mocap-clean' : ['clean.c', 'clean_out.c', 'clean_report.c', 'clean_suggest.c'],
  'mocap-synth' : ['synth.c', 'synth_skel.c', 'synth_gen.c', 'synth_out.c'],
  'mocap-convert' : ['convert.c'],
  'mocap-feed' : ['feed.c'],
  'mocap-sub' : ['sub.c', 'sub_out.c', 'sub_topics.c'],
  'mocap-ctl' : ['ctl.c'],
  'mocap-enliven' : ['enliven.c', 'enliven_profile.c'],
  'mocap-web' : ['web.c', 'web_client.c', 'web_origin.c', 'web_relay.c'],
}
# mocap-web: only with libwebsockets. The page assets install to datadir/mocapd/web
websockets_dep = dependency('libwebsockets', required : false)
web_datadir = get_option('prefix') / get_option('datadir') / 'mocapd' / 'web'
web_args = ['-DMOCAP_WEB_DATADIR="' + web_datadir + '"',
            '-DMOCAP_WEB_SRCDIR="' + meson.current_source_dir() / 'web' + '"']
client_extra = {
  'mocap-web' : {'deps' : [websockets_dep, thread_dep], 'args' : web_args},
  'mocap-clean' : {'deps' : [], 'args' : web_args},
}
# (mocap-clean --report inlines them too, so they install even without libwebsockets)
install_subdir('web', install_dir : get_option('datadir') / 'mocapd')
# Shared by every tool: usage errors, stream names, clock (client/cli.h); frames read ahead on a
# second thread (client/cli_readahead.h).
client_cli = static_library('mocap_cli', 'cli.c', 'cli_readahead.c',
  include_directories : [root_inc, build_inc],
  dependencies : [proto_dep, formats_dep, thread_dep])
client_exes = {}
foreach name, srcs : client_progs
  extra = client_extra.get(name, {'deps' : [], 'args' : []})
  if fs.exists(srcs[0]) and (name != 'mocap-web' or websockets_dep.found())
    s = []
    foreach f : srcs
      if fs.exists(f)
        s += files(f)
      endif
    endforeach
    client_exes += {name : executable(name, s,
      include_directories : [root_inc, build_inc],
      dependencies : [proto_dep, formats_dep, dsp_dep, m_dep, zmq_dep, jansson_dep, thread_dep] +
        extra['deps'],
      c_args : extra['args'],
      link_with : client_cli,
      install : true)}
  endif
endforeach
