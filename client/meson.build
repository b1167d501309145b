# client/: command-line tools, each tool's files in a folder under its name (clean/, convert/,
# ctl/, enliven/, feed/, sub/, synth/, web/), the helpers they all share in common/. The programs
# are defined here, so they build to build/client/mocap-* whatever folder their sources are in.
# Each program is built when its main source exists.
fs = import('fs')
client_progs = {
  'mocap-clean' : ['clean/clean.c', 'clean/clean_out.c', 'clean/clean_report.c',
                   'clean/clean_suggest.c', 'clean/clean_corpus.c', 'clean/clean_walk.c',
                   'clean/clean_summary.c'],
  'mocap-synth' : ['synth/synth.c', 'synth/synth_skel.c', 'synth/synth_gen.c',
                   'synth/synth_out.c'],
  'mocap-convert' : ['convert/convert.c'],
  'mocap-feed' : ['feed/feed.c'],
  'mocap-sub' : ['sub/sub.c', 'sub/sub_out.c', 'sub/sub_topics.c'],
  'mocap-ctl' : ['ctl/ctl.c'],
  'mocap-enliven' : ['enliven/enliven.c', 'enliven/enliven_profile.c'],
  'mocap-web' : ['web/web.c', 'web/web_client.c', 'web/web_origin.c', 'web/web_relay.c',
    'web/web_hswatch.c'],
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
# (mocap-clean --report inlines them too, so they install even without libwebsockets). The page
# assets share client/web/ with mocap-web's C, which does not install.
web_c_files = []
foreach f : client_progs['mocap-web']
  web_c_files += [fs.name(f), fs.name(fs.replace_suffix(f, '.h'))]
endforeach
install_subdir('web', install_dir : get_option('datadir') / 'mocapd', exclude_files : web_c_files)
# Shared by every tool: usage errors, stream names, clock (client/common/cli.h); frames read ahead
# on a second thread (client/common/cli_readahead.h).
client_cli = static_library('mocap_cli', 'common/cli.c', 'common/cli_readahead.c', 'common/cli_curve.c',
  include_directories : [root_inc, build_inc],
  dependencies : [proto_dep, formats_dep, thread_dep, zmq_dep])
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
