"""The results layer: what a run produces, the streaming writer and the one reader.

- ``records``: ``StepRecord`` (one output level, handed to the observers) and ``RunData``
  (a run as arrays, what the viewers and plots read);
- ``deferred``: ``DeferredRecord``, the loop's records (the level's state kept, values derived
  when read);
- ``writer``: ``ResultsWriter``, which streams the levels into a results folder (its file work
  optionally on a thread: ``background``);
- ``reader``: ``load_timeseries``, ``load_cable``, ``load_run``, ``iter_run``, ``read_chunk``;
- ``states``: cable/'s chunk files of format 2 (the node states; the tables derived on load);
- ``layout``: the names of the folder's files and columns (docs/results-format.md).
"""

from towflight.results.layout import (
    CABLE_ARRAYS,
    CABLE_DIR,
    CHECKPOINT_DIR,
    CONTRACT_COLUMNS,
    RUN_FILES,
    chunk_path,
    chunk_paths,
)
from towflight.results.reader import (
    iter_run,
    load_cable,
    load_run,
    load_scenario_file,
    load_summary,
    load_timeseries,
    read_chunk,
    scenario_name_of,
)
from towflight.results.records import RunData, StepObserver, StepRecord
from towflight.results.writer import ResultsWriter, chunk_levels_for

__all__ = [
    "CABLE_ARRAYS",
    "CABLE_DIR",
    "CHECKPOINT_DIR",
    "CONTRACT_COLUMNS",
    "RUN_FILES",
    "ResultsWriter",
    "RunData",
    "StepObserver",
    "StepRecord",
    "chunk_levels_for",
    "chunk_path",
    "chunk_paths",
    "iter_run",
    "load_cable",
    "load_run",
    "load_scenario_file",
    "load_summary",
    "load_timeseries",
    "read_chunk",
    "scenario_name_of",
]
