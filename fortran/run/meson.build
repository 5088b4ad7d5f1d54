# The table of the measures, as Fortran.
generated = custom_target('sph_record',
  input: [generate_tables, 'measures.toml'],
  output: ['sph_record.f90', 'measures.json'],
  command: [py, '@INPUT0@', 'measures', '@INPUT1@', '@OUTPUT0@', '@OUTPUT1@'],
  install: true,
  install_dir: [false, table_json_dir],
  install_tag: [false, 'python-runtime'])
core_sources += [generated[0], files(
  'sph_measures.f90',
  'sph_run_state.f90',
  'sph_restart.f90',
  'sph_run_files.f90',
  'sph_run.f90',
)]
