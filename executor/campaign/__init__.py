"""Campaigns (issue 22): a grid of runs -- task scripts or planning cases, seeds, run options --
executed as independent Ray tasks, each row streamed into one SQLite file, and read back
as tables and plots.

  spec.py    the YAML grid, checked before anything runs (file:line:col), expanded to runs
  execute.py one run, inside a Ray worker: a task through the Runner, or a planning case
  store.py   the SQLite file (one row per run, keyed by a hash of what determines it)
  engine.py  Ray: started or reached, runs submitted, retried, counted once, progress
  summary.py ``campaign report``: success with Wilson intervals, medians, p95, box plots
"""
