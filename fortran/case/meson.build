# The tables of the settings and of the derived numbers, as Fortran.
foreach table : [['settings', 'sph_settings'], ['derived', 'sph_case_type']]
  generated = custom_target(table[1],
    input: [generate_tables, table[0] + '.toml'],
    output: [table[1] + '.f90', table[0] + '.json'],
    command: [py, '@INPUT0@', table[0], '@INPUT1@', '@OUTPUT0@', '@OUTPUT1@'],
    install: true,
    install_dir: [false, table_json_dir],
    install_tag: [false, 'python-runtime'])
  core_sources += generated[0]
endforeach
core_sources += files(
  'sph_values.f90',
  'sph_namelist.f90',
  'sph_case_input.f90',
  'sph_schedule.f90',
  'sph_case_derive.f90',
  'sph_case_checks.f90',
  'sph_case.f90',
  'sph_report.f90',
)
