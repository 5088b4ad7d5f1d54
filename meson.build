project('sphchannel', 'fortran', 'c',
  version: '0.1.0',
  license: 'MIT',
  meson_version: '>= 1.1.0',
  default_options: ['buildtype=release', 'b_ndebug=if-release'])

# The Fortran core is built once, as a static library, and linked into both
# the f2py extension (sphchannel._core) and the executable sphchannel-fortran.
py = import('python').find_installation(pure: false)
py_dep = py.dependency()
openmp = dependency('openmp', language: 'fortran')

fortran_args = []
if get_option('native')
  # Not portable: only for builds that run where they are compiled.
  fortran_args += ['-march=native']
endif

# Order matters only for readers: meson resolves the module dependencies.
core_sources = files(
  'fortran/sph_kinds.f90',
  'fortran/sph_kernels.f90',
  'fortran/sph_exact.f90',
  'fortran/sph_case.f90',
  'fortran/sph_particles.f90',
  'fortran/sph_neighbours.f90',
  'fortran/sph_walls.f90',
  'fortran/sph_equations.f90',
  'fortran/sph_stability.f90',
  'fortran/sph_time_stepping.f90',
  'fortran/sph_api.f90',
)
core = static_library('sphcore', core_sources,
  pic: true,
  fortran_args: fortran_args,
  dependencies: openmp)

executable('sphchannel-fortran', 'fortran/sphchannel_main.f90',
  link_with: core,
  fortran_args: fortran_args,
  dependencies: openmp,
  install: true)

# f2py sees only the precision module (first, so real(dp) maps to double)
# and the API module with plain arguments.
numpy_include = run_command(py,
  ['-c', 'import numpy; print(numpy.get_include())'], check: true).stdout().strip()
f2py_include = run_command(py,
  ['-c', 'import numpy.f2py; print(numpy.f2py.get_include())'], check: true).stdout().strip()
wrappers = custom_target('_core_wrappers',
  input: ['fortran/sph_kinds.f90', 'fortran/sph_api.f90'],
  output: ['_coremodule.c', '_core-f2pywrappers2.f90'],
  command: [py, '-m', 'numpy.f2py', '@INPUT@', '-m', '_core', '--lower',
            '--build-dir', '@OUTDIR@'])
py.extension_module('_core',
  [wrappers, f2py_include / 'fortranobject.c'],
  include_directories: include_directories(numpy_include, f2py_include),
  link_with: core,
  link_language: 'fortran',
  dependencies: [py_dep, openmp],
  install: true,
  subdir: 'sphchannel')

py.install_sources(
  'python/sphchannel/__init__.py',
  'python/sphchannel/__main__.py',
  'python/sphchannel/case.py',
  'python/sphchannel/exact.py',
  'python/sphchannel/output.py',
  'python/sphchannel/plots.py',
  'python/sphchannel/runner.py',
  'python/sphchannel/cli.py',
  subdir: 'sphchannel')
