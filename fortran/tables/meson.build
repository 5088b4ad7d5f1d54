# The declaration tables become Fortran at build time (generate_tables.py):
# settings.toml -> sph_settings.f90 (the settings type, reading, checks),
# derived.toml -> sph_case_type.f90 (case_t), measures.toml ->
# sph_record.f90 (a snapshot's record). Their JSON forms go into the Python
# package, which reads the same declarations.
generate_tables = files('generate_tables.py')
generator_modules = files('table_common.py', 'table_settings.py', 'table_records.py')
foreach table : [['settings', 'sph_settings'], ['derived', 'sph_case_type'],
                 ['measures', 'sph_record']]
  generated = custom_target(table[1],
    input: [generate_tables, table[0] + '.toml'],
    output: [table[1] + '.f90', table[0] + '.json'],
    command: [py, '@INPUT0@', table[0], '@INPUT1@', '@OUTPUT0@', '@OUTPUT1@'],
    depend_files: generator_modules,
    install: true,
    install_dir: [false, table_json_dir],
    install_tag: [false, 'python-runtime'])
  core_sources += generated[0]
endforeach
