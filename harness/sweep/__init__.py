"""Population sweeps on Dask: over which vehicles, steps and integrators the engines agree.

``population`` (ranges, Latin hypercube) -> ``plan`` (cases and deterministic task ids) ->
``runner`` (Dask, on a LocalCluster or a scheduler) runs ``compute.run_case`` on the workers
and streams rows into ``store`` (Parquet) -> ``summary`` (accuracy maps, stability boundary,
the worst vehicles) with ``plots`` (PNG) and ``record`` (rerun). ``job`` is the command.
"""
