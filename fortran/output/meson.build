# What the build is (version, commit, native or portable, compiler).
build_info_template = configure_file(
  input: 'sph_build_info.f90.in',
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


# The run's file formats, each with one writer.
core_sources += [build_info_source, files(
  'sph_output.f90',
  'sph_vtk.f90',
  'sph_checkpoint.f90',
  'sph_provenance.f90',
)]
