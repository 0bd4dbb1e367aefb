"""Parameter sweeps on Dask (``towflight sweep``): the sweep file (spec.py), running its cases
on a local or remote cluster (execute.py) and the tidy results table (table.py)."""
