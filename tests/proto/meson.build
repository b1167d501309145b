# tests/proto/: joint classes, JSON writer, message encoders (+ schemas), config loader.
proto_tests = {
  'proto_classes' : 'test_classes.c',
  'proto_jsonw' : 'test_jsonw.c',
  'proto_msg' : 'test_msg.c',
  'proto_streamenc' : 'test_streamenc.c',
  'proto_config' : 'test_config.c',
  'proto_fastframe' : 'test_fastframe.c',
  'proto_decode' : 'test_decode.c',
  'proto_fuzz' : 'test_fuzz.c',
  'proto_hrw' : 'test_hrw.c',
  'proto_keys' : 'test_keys.c',
}
foreach name, src : proto_tests
  if fs.exists(src)
    exe = executable(name, src,
      include_directories : [root_inc, build_inc, include_directories('..')],
      dependencies : [proto_dep, dsp_dep, jansson_dep, m_dep])
    test(name, exe, suite : ['proto'], env : test_env, timeout : 60,
      args : name == 'proto_config' ? [meson.current_source_dir() / 'bad_config'] : [])
  endif
endforeach

# Every encoder's output validated against proto/schema/*.json (python3-jsonschema).
if fs.exists('msg_samples.c') and python3.found()
  samples = executable('proto_msg_samples', 'msg_samples.c',
    include_directories : [root_inc, build_inc],
    dependencies : [proto_dep, dsp_dep, jansson_dep, m_dep])
  test('proto_schema', python3,
    args : [meson.current_source_dir() / 'check_schema.py', samples,
            meson.project_source_root() / 'proto' / 'schema'],
    suite : ['proto'], env : test_env, timeout : 60, depends : samples)
endif

# Real engine output (dsp/engine.c) through the encoders, validated the same way.
if fs.exists('engine_samples.c') and fs.exists('../../dsp/engine.c') and python3.found()
  engine_samples = executable('proto_engine_samples', 'engine_samples.c',
    include_directories : [root_inc, build_inc],
    dependencies : [proto_dep, dsp_dep, jansson_dep, m_dep])
  test('proto_schema_engine', python3,
    args : [meson.current_source_dir() / 'check_schema.py', engine_samples,
            meson.project_source_root() / 'proto' / 'schema', '--engine'],
    suite : ['proto'], env : test_env, timeout : 120, depends : engine_samples)
endif

# PROTOCOL.md: the class table matches dsp/classes.c, the examples validate.
if fs.exists('check_doc.py') and fs.exists('msg_samples.c') and python3.found()
  test('proto_doc', python3,
    args : [meson.current_source_dir() / 'check_doc.py', samples,
            meson.project_source_root() / 'proto' / 'PROTOCOL.md',
            meson.project_source_root() / 'proto' / 'schema'],
    suite : ['proto'], env : test_env, timeout : 60, depends : samples)
endif
