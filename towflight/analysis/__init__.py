"""Measuring runs and studying them: the metrics, and the coupled-vs-prescribed comparison.

- ``metrics``: every measure of a run (tension ripple, peaks, path distances, orbit radius,
  settling, periods, the tow's throttle cost, ``run_summary`` for sweeps): plain functions,
  one module a theme;
- ``changes``: the changes of a scenario's commanded turn and climb rates (and the payout
  command's corners);
- ``runs``: one scenario in one tow-point mode, and the untowed flight;
- ``comparison``: ``compare``, the study of prescribed against coupled against replayed;
- ``staggering``: the co-simulation's staggering error, by refining dt;
- ``report``: the studies' CSV and markdown; ``figures``: their PNGs;
- ``steady_tow``: a scenario's steady tow solved directly (``towflight steady``);
- ``sweep``: parameter sweeps on Dask (``towflight sweep``);
- ``winch_comparison``: one manoeuvre with several winch models (``compare --winch``), its
  tables; ``winch_figures``: its PNGs;
- ``study_rows``: what the two comparisons share (each run's windows, a row by run and change).
"""
