# formats/: motion-capture file readers and writers.
fs = import('fs')
formats_sources = []
foreach f : ['reader.c', 'reader_priv.c', 'csv.c', 'csv_write.c', 'htr.c', 'htr_head.c', 'bvh.c', 'trc.c', 'c3d.c', 'kin.c',
             'textio.c', 'outfile.c', 'elan.c', 'htr_write.c', 'bvh_write.c',
             'anim.c', 'anim_bvh.c', 'anim_htr.c', 'anim_data.c', 'xdf.c', 'xdf_mocap.c', 'c3d_write.c', 'trc_write.c']
  if fs.exists(f)
    formats_sources += files(f)
  endif
endforeach
formats_lib = static_library('mocap_formats', formats_sources,
  include_directories : root_inc,
  dependencies : [num_dep, m_dep])
formats_dep = declare_dependency(link_with : formats_lib, include_directories : root_inc,
  dependencies : [num_dep, m_dep])
