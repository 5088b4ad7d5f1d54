project('sphchannel', 'fortran', 'c',
  version: '0.2.0',
  license: 'MIT',
  meson_version: '>= 1.1.0',
  default_options: ['buildtype=release', 'b_ndebug=if-release', 'b_lto=true'])

# The Fortran core is built once, as a static library, and linked into both
# the f2py extension (sphchannel._core) and the executable sphchannel-fortran.
# Link-time optimisation lets gfortran inline small procedures across
# modules (the periodic minimum image in the pair loop).
py = import('python').find_installation(pure: false)
py_dep = py.dependency()
openmp = dependency('openmp', language: 'fortran')
fc = meson.get_compiler('fortran')

# -ffp-contract=off: no fused multiply-adds formed by the compiler, so that
# the numbers follow the source's operations alone: the same on a native
# build (FMA) as on a portable one, and unchanged by a rewrite that keeps
# the arithmetic (measured: no difference in speed on the pair loop).
fortran_args = ['-ffp-contract=off']
if get_option('native')
  # Not portable: only for builds that run where they are compiled.
  fortran_args += ['-march=native']
endif

# Generated sources: the settings (from the table; its JSON form goes into
# the Python package) and what the build is.
# Generated sources: the declaration tables (settings, derived numbers,
# measures) as Fortran, and their JSON forms for the Python package.
generated = []
foreach table : [['settings', 'sph_settings'], ['derived', 'sph_case_type'],
                 ['measures', 'sph_record']]
  generated += custom_target(table[1],
    input: ['fortran/generate_tables.py', 'fortran' / table[0] + '.toml'],
    output: [table[1] + '.f90', table[0] + '.json'],
    command: [py, '@INPUT0@', table[0], '@INPUT1@', '@OUTPUT0@', '@OUTPUT1@'],
    install: true,
    install_dir: [false, py.get_install_dir() / 'sphchannel'],
    install_tag: [false, 'python-runtime'])
endforeach
generated_sources = [generated[0][0], generated[1][0], generated[2][0]]
build_info_template = configure_file(
  input: 'fortran/sph_build_info.f90.in',
  output: 'sph_build_info.f90.in',
  configuration: {
    'VERSION': meson.project_version(),
    'NATIVE': get_option('native') ? '.true.' : '.false.',
    'COMPILER': fc.get_id() + ' ' + fc.version(),
    'VCS_TAG': '@VCS_TAG@',
  })
build_info_source = vcs_tag(
  input: build_info_template,
  output: 'sph_build_info.f90',
  command: ['git', '-C', meson.project_source_root(), 'describe', '--always',
            '--dirty', '--abbrev=12'],
  fallback: 'unknown')

# -fno-semantic-interposition: in the extension (a shared object) gcc would
# otherwise assume that any of the core's procedures may be replaced at load
# time and inline none of them across modules; the Python API stepped 1.6x
# slower than the executable (the paper case's full lattice, one thread,
# 6.4 s against 4.0 s for 2000 steps), with the same numbers.
# Order matters only for readers: meson resolves the module dependencies.
core_sources = files(
  'fortran/sph_kinds.f90',
  'fortran/sph_threads.f90',
  'fortran/sph_text.f90',
  'fortran/sph_values.f90',
  'fortran/sph_namelist.f90',
  'fortran/sph_json.f90',
  'fortran/sph_case_input.f90',
  'fortran/sph_case_derive.f90',
  'fortran/sph_case_checks.f90',
  'fortran/sph_case.f90',
  'fortran/sph_schedule.f90',
  'fortran/sph_report.f90',
  'fortran/sph_periodic.f90',
  'fortran/sph_kernels.f90',
  'fortran/sph_exact.f90',
  'fortran/sph_particles.f90',
  'fortran/sph_drive.f90',
  'fortran/sph_flow_measures.f90',
  'fortran/sph_growth.f90',
  'fortran/sph_reduction.f90',
  'fortran/sph_neighbours.f90',
  'fortran/sph_walls.f90',
  'fortran/sph_equations.f90',
  'fortran/sph_stability.f90',
  'fortran/sph_time_stepping.f90',
  'fortran/sph_files.f90',
  'fortran/sph_output.f90',
  'fortran/sph_vtk.f90',
  'fortran/sph_checkpoint.f90',
  'fortran/sph_provenance.f90',
  'fortran/sph_signals.f90',
  'fortran/sph_measures.f90',
  'fortran/sph_run_state.f90',
  'fortran/sph_restart.f90',
  'fortran/sph_run_files.f90',
  'fortran/sph_run.f90',
  'fortran/sph_registry.f90',
  'fortran/sph_api.f90',
)
core = static_library('sphcore', [core_sources, generated_sources, build_info_source],
  pic: true,
  fortran_args: fortran_args + ['-fno-semantic-interposition'],
  dependencies: openmp)

# -fno-backtrace: gfortran's runtime would otherwise install its own handlers
# of fatal signals; the executable handles the stop signals itself
# (sph_signals: SIGINT, SIGTERM, SIGHUP stop the run with its files, SIGXFSZ
# is ignored so a write past a file-size limit fails with EFBIG instead).
executable('sphchannel-fortran', 'fortran/sphchannel_main.f90',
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

# The paper's cases ship inside the package (cases/ stays their one copy).
install_subdir('cases', install_dir: py.get_install_dir() / 'sphchannel',
  install_tag: 'python-runtime')

py.install_sources(
  'python/sphchannel/__init__.py',
  'python/sphchannel/__main__.py',
  'python/sphchannel/_native.py',
  'python/sphchannel/case.py',
  'python/sphchannel/cases.py',
  'python/sphchannel/exact.py',
  'python/sphchannel/output.py',
  'python/sphchannel/plots.py',
  'python/sphchannel/runner.py',
  'python/sphchannel/settings.py',
  'python/sphchannel/cli.py',
  'python/sphchannel/sweep.py',
  'python/sphchannel/_point.py',
  subdir: 'sphchannel')
