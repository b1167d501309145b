# tests/layout/: the house's plan holds: floors and circles (check_layers.py, on the sources and the
# built objects) and doc/ARCHITECTURE.md naming only files that exist (check_doc_paths.py).
if python3.found()
  test('layout_layers', python3,
    args : [files('check_layers.py'), meson.project_source_root(), meson.project_build_root()],
    suite : ['layout'], env : test_env, timeout : 60)
  test('layout_architecture_doc', python3,
    args : [files('check_doc_paths.py'), meson.project_source_root(),
            meson.project_source_root() / 'doc' / 'ARCHITECTURE.md'],
    suite : ['layout'], env : test_env, timeout : 30)
endif
