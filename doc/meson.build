# doc/: man pages written in scdoc, built when scdoc is found and installed into mandir/manN.
scdoc_prog = find_program('scdoc', required : false)
man_pages = ['mocapd.8', 'mocapd.conf.5', 'mocap-feed.1', 'mocap-sub.1', 'mocap-ctl.1',
             'mocap-clean.1', 'mocap-synth.1', 'mocap-convert.1', 'mocap-enliven.1', 'mocap-web.1',
             'mocap-hub.8']
if scdoc_prog.found()
  foreach page : man_pages
    section = page.split('.')[-1]
    custom_target(page, input : page + '.scd', output : page, command : [scdoc_prog],
      feed : true, capture : true, build_by_default : true, install : true,
      install_dir : get_option('mandir') / ('man' + section))
  endforeach
endif
