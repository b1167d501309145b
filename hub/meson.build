# hub/: mocap-hub, several mocapd behind one publish and one control endpoint (floor 4, beside
# daemon/ and client/; uses proto/).
mocap_hub_exe = executable('mocap-hub',
  files('main.c', 'hub.c', 'hub_ctl.c', 'member.c', 'hub_conf.c', 'hub_log.c', 'hub_sec.c'),
  include_directories : [root_inc, build_inc],
  dependencies : [net_dep, proto_dep, jansson_dep, zmq_dep, thread_dep, systemd_dep],
  install : true,
  install_dir : get_option('sbindir'))
