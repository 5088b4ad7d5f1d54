# Loading a case: its file and overrides read, checked, its numbers derived.
core_sources += files(
  'sph_namelist.f90',
  'sph_case_input.f90',
  'sph_vertex_files.f90',
  'sph_schedule.f90',
  'sph_case_derive.f90',
  'sph_case_checks.f90',
  'sph_case.f90',
  'sph_report.f90',
)
