# -fno-backtrace: gfortran's runtime would otherwise install its own handlers
# of fatal signals; the executable handles the stop signals itself
# (sph_signals: SIGINT, SIGTERM, SIGHUP stop the run with its files, SIGXFSZ
# is ignored so a write past a file-size limit fails with EFBIG instead).
executable('sphchannel-fortran', 'sphchannel_main.f90',
  link_with: core,
  fortran_args: fortran_args + ['-fno-backtrace'],
  dependencies: openmp,
  install: true)

# f2py sees only the precision module (first, so real(dp) maps to double)
# and the API module with plain arguments.
numpy_include = run_command(py,
  ['-c', 'import numpy; print(numpy.get_include())'], check: true).stdout().strip()
f2py_include = run_command(py,
  ['-c', 'import numpy.f2py; print(numpy.f2py.get_include())'], check: true).stdout().strip()
api_source = files('sph_api.f90')
wrappers = custom_target('_core_wrappers',
  input: [kinds_source, api_source],
  output: ['_coremodule.c', '_core-f2pywrappers2.f90'],
  command: [py, '-m', 'numpy.f2py', '@INPUT@', '-m', '_core', '--lower',
            '--build-dir', '@OUTDIR@'])
# The API and what it keeps between calls (sph_registry) are the
# extension's own; the executable needs neither.
py.extension_module('_core',
  [wrappers, f2py_include / 'fortranobject.c', api_source, 'sph_registry.f90'],
  include_directories: include_directories(numpy_include, f2py_include),
  link_with: core,
  link_language: 'fortran',
  fortran_args: fortran_args + ['-fno-semantic-interposition'],
  dependencies: [py_dep, openmp],
  install: true,
  subdir: 'sphchannel')

