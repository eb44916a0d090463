"""quadplan's Python side: benchmark sweeps, results database, reports, scale-out, tuning.

Modules:
  db           SQLite results database (schema, inserts, queries)
  sweep        sweep configuration (YAML or --maps/--combos), seeds, map and episode specs
  runner       one isolated subprocess per map generation / episode, result records
  distributed  executors: serial, process pool, Dask (LocalCluster or tcp://scheduler)
  report       tables, figures, CSV and OMPL benchmark-log export, throughput projection
  tune         Optuna hyper-parameter tuning on a map set
  paper        the reference paper's Tables I and II
"""

__version__ = "0.1.0"
