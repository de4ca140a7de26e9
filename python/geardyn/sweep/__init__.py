"""Parameter sweeps, by concern: `spec` (what is computed, the grid of points),
`run` (running chunks of points; `geardyn.sweep.run.sweep` is the entry point),
`store` (the Zarr store, `open_sweep`), `dask` (the distributed runner).

Import the submodules by their full names (`from geardyn.sweep.store import
open_sweep`): the name `geardyn.sweep` is the function `sweep` once `geardyn`
is imported, and this package itself defines nothing.
"""
