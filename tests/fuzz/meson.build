# tests/fuzz/: libFuzzer harnesses (LLVMFuzzerTestOneInput). Every build runs each harness once
# over its committed corpus (hand-made seeds and regression inputs) through driver.c (any
# compiler, seconds); -Dfuzz=true (clang-14, bench/README.md "Fuzzing") also builds the libFuzzer
# binaries and the campaign benchmarks (tools/fuzz.sh: each harness to 10 M execs or 20 min,
# whichever first): meson test -C build-fuzz --benchmark --verbose fuzz-campaign.
web_src = meson.project_source_root() / 'client' / 'web'
fuzz_harnesses = {
  'frame_diff' : ['fuzz_frame_diff.c'],
  'ingest' : ['fuzz_ingest.c'],
  'config' : ['fuzz_config.c'],
  'ctl' : ['fuzz_ctl.c'],
  'web' : ['fuzz_web.c', web_src / 'web_client.c', web_src / 'web_origin.c'],
  'formats' : ['fuzz_formats.c'],
  'xdf' : ['fuzz_xdf.c'],
  'keys' : ['fuzz_keys.c'],
}
fuzz_sh = find_program(meson.project_source_root() / 'tools' / 'fuzz.sh')
fuzz_bins = []
foreach name, src : fuzz_harnesses
  corpus = meson.current_source_dir() / 'corpus' / name
  drv = executable('fuzz-' + name + '-corpus', src + ['driver.c'],
    include_directories : [root_inc],
    dependencies : [proto_dep, jansson_dep, m_dep])
  extra = []
  if name == 'xdf' # the XDF fixtures and the bad-file corpus as they are (no format byte)
    extra = [meson.current_source_dir() / '..' / 'formats' / 'xdf',
             meson.current_source_dir() / '..' / 'formats' / 'bad']
  endif
  test('fuzz-' + name, drv, args : [corpus] + extra, suite : ['fuzz'])
  if get_option('fuzz')
    fz = executable('fuzz-' + name, src,
      include_directories : [root_inc],
      dependencies : [proto_dep, jansson_dep, m_dep],
      c_args : ['-fsanitize=fuzzer'], link_args : ['-fsanitize=fuzzer'])
    fuzz_bins += fz
    benchmark('fuzz-campaign-' + name, fuzz_sh, args : ['-C', meson.project_build_root(), name],
      depends : [fz, client_exes['mocap-feed']], suite : ['fuzz'], env : test_env, timeout : 0)
  endif
endforeach
if get_option('fuzz')
  benchmark('fuzz-campaign', fuzz_sh, args : ['-C', meson.project_build_root()],
    depends : fuzz_bins + [client_exes['mocap-feed']], suite : ['fuzz'], env : test_env,
    timeout : 0)
endif
