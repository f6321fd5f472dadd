"""Parameter studies of the quarter car (``suspension-study``); no ROS.

Grids (full factorial) and random draws (Monte Carlo) of the loop's parameters, over one or more
scenario files, run here, on local processes or on a Dask cluster, one row of metrics per
variant (docs/studies.md):

- :mod:`~suspension_ros.studies.spec`: the ``--grid`` and ``--random`` specifications;
- :mod:`~suspension_ros.studies.variants`: the variants (factorial order, reproducible draws);
- :mod:`~suspension_ros.studies.evaluate`: the unit of work shipped to workers,
  :func:`~suspension_ros.studies.evaluate.evaluate_chunk`;
- :mod:`~suspension_ros.studies.execution`: this process, local processes, Dask;
- :mod:`~suspension_ros.studies.runner`: a whole study, from its definition to its rows;
- :mod:`~suspension_ros.studies.metric_set`, :mod:`~suspension_ros.studies.table`,
  :mod:`~suspension_ros.studies.plots`: which metrics, the CSV table, the plots.

This package imports nothing heavy at import time (its workers import only what
``evaluate_chunk`` needs; matplotlib comes with :mod:`~suspension_ros.studies.plots`, Dask with
:func:`~suspension_ros.studies.execution.run_dask`).
"""
