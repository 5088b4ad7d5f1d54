project('sphchannel', 'fortran', 'c',
  version: '0.2.0',
  license: 'MIT',
  meson_version: '>= 1.1.0',
  default_options: ['buildtype=release', 'b_ndebug=if-release', 'b_lto=true'])

# The Fortran core (fortran/, a folder a layer: see fortran/README.md) is
# built once, as a static library, and linked into both the f2py extension
# (sphchannel._core) and the executable sphchannel-fortran (fortran/front).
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

# The declaration tables (settings, derived numbers, measures) become
# Fortran at build time, and their JSON forms go into the Python package.
table_json_dir = py.get_install_dir() / 'sphchannel'

# Each folder adds its sources, in the order of the layers (each uses only
# those before it; fortran/README.md): meson resolves the module
# dependencies within the list.
core_sources = []
subdir('fortran/base')
subdir('fortran/tables')
subdir('fortran/physics')
subdir('fortran/case')
subdir('fortran/output')
subdir('fortran/run')

# -fno-semantic-interposition: in the extension (a shared object) gcc would
# otherwise assume that any of the core's procedures may be replaced at load
# time and inline none of them across modules; the Python API stepped 1.6x
# slower than the executable (the paper case's full lattice, one thread,
# 6.4 s against 4.0 s for 2000 steps), with the same numbers.
core = static_library('sphcore', core_sources,
  pic: true,
  fortran_args: fortran_args + ['-fno-semantic-interposition'],
  dependencies: openmp)

# The front ends: the executable and the f2py extension.
subdir('fortran/front')

# The paper's cases ship inside the package (cases/ stays their one copy).
install_subdir('cases', install_dir: py.get_install_dir() / 'sphchannel',
  install_tag: 'python-runtime')

subdir('python/sphchannel')
