# The run: its state, its measures, restarts, its files, the driver.
core_sources += files(
  'sph_measures.f90',
  'sph_run_state.f90',
  'sph_restart.f90',
  'sph_run_files.f90',
  'sph_packing_store.f90',
  'sph_run.f90',
)
