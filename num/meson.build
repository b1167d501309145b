# num/: exact decimal text <-> double, the ground floor under formats/ and proto/ (guarantees in num/fastfloat.h and num/numfmt.h).
num_lib = static_library('mocap_num', files('fastfloat.c', 'numfmt.c'),
  include_directories : root_inc,
  dependencies : [m_dep])
num_dep = declare_dependency(link_with : num_lib, include_directories : root_inc,
  dependencies : [m_dep])
