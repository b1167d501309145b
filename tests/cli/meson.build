# tests/cli/: the command-line tools end to end.
if python3.found() and client_exes.has_key('mocap-clean')
  test('clean-bad-input', python3,
    args : [meson.current_source_dir() / 'check_bad.py', client_exes['mocap-clean']],
    suite : ['cli'], env : test_env, timeout : 120, depends : client_exes['mocap-clean'])
  if client_exes.has_key('mocap-synth')
    test('clean-end-to-end', python3,
      args : [meson.current_source_dir() / 'check_clean.py', client_exes['mocap-synth'],
              client_exes['mocap-clean'], meson.project_source_root() / 'proto' / 'schema'],
      suite : ['cli'], env : test_env, timeout : 300,
      depends : [client_exes['mocap-clean'], client_exes['mocap-synth']])
  endif
endif

# filter.method "fft" (issue 15): mocap-clean's settled output against the numpy definition over
# the run-length grid, --summary, --elan/-o DIR made like mkdir -p, --report, mocapd's refusal.
if python3.found() and client_exes.has_key('mocap-clean')
  test('clean-fft', python3,
    args : [meson.current_source_dir() / 'check_fftclean.py', client_exes['mocap-clean'], mocapd_exe],
    suite : ['cli'], env : test_env, timeout : 300,
    depends : [client_exes['mocap-clean'], mocapd_exe])
endif

# mocap-clean over a corpus (issue 19): walk, resume, interruption, summary, shards, merge; and the
# Slurm job array on a private single-node Slurm (skips, exit 77, without root or slurm-wlm/munge).
if python3.found() and client_exes.has_key('mocap-clean') and client_exes.has_key('mocap-synth')
  test('clean-corpus', python3,
    args : [meson.current_source_dir() / 'test_corpus.py', client_exes['mocap-clean'],
            client_exes['mocap-synth']],
    suite : ['cli'], env : test_env, timeout : 120,
    depends : [client_exes['mocap-clean'], client_exes['mocap-synth']])
  test('clean-slurm', python3,
    args : [meson.current_source_dir() / 'test_slurm.py', client_exes['mocap-clean'],
            client_exes['mocap-synth'],
            meson.project_source_root() / 'tools' / 'slurm' / 'mocap-clean.sbatch'],
    suite : ['cli', 'slurm'], env : test_env, timeout : 180, is_parallel : false,
    depends : [client_exes['mocap-clean'], client_exes['mocap-synth']])
endif

# mocap-synth's own tests live in tests/cli/synth/ (owner: synth). Keep this block.
if fs.exists('synth' / 'meson.build')
  subdir('synth')
endif

# Live pipeline (issue 4, owner: clients): mocap-feed, mocap-sub, mocap-ctl against the real
# mocapd on ipc:// endpoints in a temp dir; the default config and the systemd unit.
live_progs = ['mocap-feed', 'mocap-sub', 'mocap-ctl', 'mocap-clean', 'mocap-synth', 'mocap-enliven']
live_ok = python3.found()
foreach p : live_progs
  live_ok = live_ok and client_exes.has_key(p)
endforeach
if live_ok
  live_depends = [mocapd_exe]
  foreach p : live_progs
    live_depends += client_exes[p]
  endforeach
  foreach t : [['live-roundtrip', 'test_live_roundtrip.py', 300],
               ['live-feed', 'test_live_feed.py', 300],
               ['live-zeroloss', 'test_live_zeroloss.py', 600],
               ['live-kill', 'test_live_kill.py', 300],
               ['live-ctl', 'test_live_ctl.py', 300],
               ['live-sub', 'test_live_sub.py', 600],
               ['live-cli', 'test_live_cli.py', 120],
               ['live-docs', 'test_live_docs.py', 120],
               ['live-settled-edges', 'test_live_settled_edges.py', 300],
               ['live-security', 'test_live_security.py', 300]]
    if fs.exists(t[1])
      test(t[0], python3, args : [meson.current_source_dir() / t[1]],
        suite : ['cli'], env : test_env, timeout : t[2], depends : live_depends)
    endif
  endforeach
endif
if python3.found()
  test('live-default-config', python3,
    args : [meson.current_source_dir() / 'test_live_config.py', mocapd_exe,
            meson.project_source_root() / 'systemd' / 'mocapd.json', mocapd_unit],
    suite : ['cli'], env : test_env, timeout : 120,
    depends : client_exes.has_key('mocap-ctl') ? [mocapd_exe, client_exes['mocap-ctl']] : [mocapd_exe])
endif
if fs.exists(meson.project_source_root() / 'client' / 'sub' / 'sub_topics.c')
  test('live-sub-topics', executable('test_sub_topics',
      ['live/test_sub_topics.c', meson.project_source_root() / 'client' / 'sub' / 'sub_topics.c'],
      include_directories : [root_inc, build_inc]),
    suite : ['cli'], env : test_env, timeout : 60)
endif
# Frames read ahead on a second thread (client/common/cli_readahead.c, used by mocap-clean and
# mocap-convert): the same frames and errors as the reader's own, early ends, no leaks.
test('cli-readahead', executable('test_readahead', 'test_readahead.c',
    include_directories : [root_inc, build_inc], link_with : client_cli,
    dependencies : [formats_dep, thread_dep]),
  suite : ['cli'], env : test_env, timeout : 120)
