kinds_source = files('sph_kinds.f90')
core_sources += [kinds_source, files(
  'sph_text.f90',
  'sph_values.f90',
  'sph_json.f90',
  'sph_refusals.f90',
  'sph_files.f90',
  'sph_signals.f90',
  'sph_threads.f90',
)]
