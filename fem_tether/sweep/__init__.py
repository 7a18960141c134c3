"""Parameter studies: ``[sweep]`` tables, mode labels and branch tracking, sweep tables.

- :mod:`fem_tether.sweep.expand`: the ``[sweep]`` table -> validated points;
- :mod:`fem_tether.sweep.labels`: plane, n, node count and kind of each mode;
- :mod:`fem_tether.sweep.tracking`: branches followed by the modal assurance criterion;
- :mod:`fem_tether.sweep.point`: one point through :func:`fem_tether.pipeline.solve_case`;
- :mod:`fem_tether.sweep.executors`: a local process pool or a Dask cluster;
- :mod:`fem_tether.sweep.batch`: analyses cheaper over many points at once (their batch
  executors, e.g. :mod:`fem_tether.sweep.batch_stability` for a Floquet chart);
- :mod:`fem_tether.sweep.table`: the table (CSV, Parquet), written atomically;
- :mod:`fem_tether.sweep.figures`: branch lines, Campbell diagram, heat maps;
- :mod:`fem_tether.sweep.run`: :func:`run_sweep`, what ``fem-tether sweep`` does, and
  :func:`~fem_tether.sweep.run.collect` (in memory, what the studies use).

Only the light modules are imported here (the labels are used by the modal analysis).
"""

from __future__ import annotations
