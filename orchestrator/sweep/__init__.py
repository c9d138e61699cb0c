"""Parameter sweeps: specs (spec), grids (grid), worker processes (worker), the engine that runs
points locally or on Dask (engine), the results table (table) and the real point (point)."""
