"""Running virtual tests: one test end to end, task units and their cache,
dask scheduling, the sweep of a study's grid, the evaluator of model variants
and the study Dataset. Imports only pipeline.spec."""
