# net/: ZeroMQ-level helpers shared by mocapd and mocap-hub (CURVE, the ZAP handler); floor 3,
# between proto/ and daemon/, hub/, client/. Logs only through a callback the caller supplies.
net_lib = static_library('mocap_net', files('zap.c', 'curve.c'),
  include_directories : root_inc,
  dependencies : [proto_dep, jansson_dep, zmq_dep, thread_dep])
net_dep = declare_dependency(link_with : net_lib, include_directories : root_inc,
  dependencies : [proto_dep, jansson_dep, zmq_dep, thread_dep])
