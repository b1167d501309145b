# daemon/: mocapd.
mocapd_exe = executable('mocapd',
  files('main.c', 'server.c', 'server_out.c', 'server_ctl.c', 'server_priv.c', 'server_raw.c', 'worker.c', 'worker_raw.c', 'stream.c', 'log.c', 'zsend.c', 'recent.c',
        'notify.c', 'restart.c', 'security.c', 'peers.c'),
  include_directories : [root_inc, build_inc],
  dependencies : [net_dep, proto_dep, dsp_dep, jansson_dep, zmq_dep, thread_dep, m_dep, systemd_dep],
  install : true,
  install_dir : get_option('sbindir'))
