# The Python package: its modules (only those listed are installed).
py.install_sources(
  '__init__.py',
  '__main__.py',
  '_native.py',
  'case.py',
  'cases.py',
  'exact.py',
  'output.py',
  'plots.py',
  'runner.py',
  'settings.py',
  'cli.py',
  'sweep.py',
  'sweep_file.py',
  'errors.py',
  'progress.py',
  '_point.py',
  subdir: 'sphchannel')
