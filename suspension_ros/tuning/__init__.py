"""Tuning a quarter car's controller or damper parameters against its metrics (no rclpy).

``suspension-tune`` (``cli/tune.py``) is argument parsing and output; the work is here:

- :mod:`~suspension_ros.tuning.specs`: the tuned parameters, objective terms and constraints,
  parsed and checked;
- :mod:`~suspension_ros.tuning.problem`: the roads and how every variant scenario is built;
- :mod:`~suspension_ros.tuning.evaluate`: a population of parameter vectors run on every road,
  the runs' metrics (``full_metrics``), remembered;
- :mod:`~suspension_ros.tuning.objective`: objective and constraint values from the metrics;
- :mod:`~suspension_ros.tuning.optimise`: differential evolution, then an SLSQP polish;
- :mod:`~suspension_ros.tuning.pareto`, :mod:`~suspension_ros.tuning.pareto_plot`: the
  comfort / road-holding front, CSV and PNG;
- :mod:`~suspension_ros.tuning.overlay`: the tuned values as a params-file overlay.

docs/tuning.md describes the method and the check against a known optimum.
"""
