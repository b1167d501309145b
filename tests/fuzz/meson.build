# tests/fuzz/: libFuzzer harnesses (LLVMFuzzerTestOneInput). Every build runs each harness once
# over its seed corpus through driver.c (any compiler, seconds); -Dfuzz=true (clang) also builds
# the libFuzzer binaries and a benchmark target per harness that runs a campaign
# (FUZZ_SECONDS, default 60, each): meson test -C build-fuzz --benchmark --suite fuzz.
fuzz_harnesses = {
  'frame_diff' : 'fuzz_frame_diff.c',
  'ingest' : 'fuzz_ingest.c',
  'config' : 'fuzz_config.c',
  'formats' : 'fuzz_formats.c',
  'keys' : 'fuzz_keys.c',
}
foreach name, src : fuzz_harnesses
  corpus = meson.current_source_dir() / 'corpus' / name
  drv = executable('fuzz-' + name + '-corpus', [src, 'driver.c'],
    include_directories : [root_inc],
    dependencies : [proto_dep, jansson_dep, m_dep])
  test('fuzz-' + name, drv, args : [corpus], suite : ['fuzz'])
  if get_option('fuzz')
    fz = executable('fuzz-' + name, src,
      include_directories : [root_inc],
      dependencies : [proto_dep, jansson_dep, m_dep],
      c_args : ['-fsanitize=fuzzer'], link_args : ['-fsanitize=fuzzer'])
    work = meson.current_build_dir() / 'corpus-' + name
    benchmark('fuzz-campaign-' + name, find_program('sh'),
      args : ['-c', 'mkdir -p "$1" && exec "$2" -max_total_time="${FUZZ_SECONDS:-60}" ' +
              '-print_final_stats=1 -artifact_prefix="$1/../crash-' + name + '-" "$1" "$3"',
              'sh', work, fz.full_path(), corpus],
      depends : fz, suite : ['fuzz'], timeout : 0)
  endif
endforeach
