project('mocapd', 'c',
  version : '0.1.0',
  license : 'MIT',
  meson_version : '>= 0.63',
  default_options : [
    'c_std=gnu11',
    'warning_level=3',
    'buildtype=debugoptimized',
    'b_ndebug=if-release',
  ])

cc = meson.get_compiler('c')
add_project_arguments(cc.get_supported_arguments([
  '-Wshadow', '-Wstrict-prototypes', '-Wmissing-prototypes', '-Wno-unused-parameter',
  '-Wpointer-arith', '-Wformat=2', '-Wvla', '-fno-math-errno',
]), language : 'c')
add_project_arguments('-D_GNU_SOURCE', language : 'c')
if get_option('fuzz') # coverage for libFuzzer in every library the harnesses link (tests/fuzz)
  add_project_arguments('-fsanitize=fuzzer-no-link', language : 'c')
endif

m_dep = cc.find_library('m', required : true)
thread_dep = dependency('threads')
zmq_dep = dependency('libzmq')
fftw_dep = dependency('fftw3')
jansson_dep = dependency('jansson')
systemd_dep = dependency('libsystemd', required : get_option('systemd'))

root_inc = include_directories('.')
conf = configuration_data()
conf.set_quoted('MOCAPD_VERSION', meson.project_version())
conf.set('HAVE_LIBSYSTEMD', systemd_dep.found() ? 1 : 0)
configure_file(output : 'config.h', configuration : conf)
build_inc = include_directories('.')

python3 = find_program('/usr/bin/python3', 'python3', required : false)

subdir('dsp')
subdir('num')
subdir('formats')
subdir('proto')
subdir('net')
subdir('daemon')
subdir('hub')
subdir('client')
subdir('systemd')
subdir('doc')
subdir('tests')
subdir('bench')

# The default test setup leaves out the slow suite; `meson test --setup slow`
# (or `--suite slow`) runs it.
add_test_setup('default', is_default : true, exclude_suites : ['slow'])
add_test_setup('slow')
