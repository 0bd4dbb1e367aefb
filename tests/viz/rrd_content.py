"""What a .rrd recording holds, read back with rerun's own reader (for the tests)."""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path

import rerun.chunk

from towflight.viz.rerun_entities import TIMELINE


def read_recording(path: Path) -> dict[str, dict[str, dict[int, object]]]:
    """entity -> component -> {time in ns (or -1 for static): value of that row}."""
    store = rerun.chunk.RrdReader(path).stream().collect()
    content: dict[str, dict[str, dict[int, object]]] = defaultdict(lambda: defaultdict(dict))
    for chunk in store.stream():
        batch = chunk.to_record_batch()
        names = batch.schema.names
        if chunk.is_static:
            times = [-1] * batch.num_rows
        else:
            times = [int(v.value) for v in batch.column(names.index(TIMELINE))]
        for name in names:
            if name in (TIMELINE, "rerun.controls.RowId"):
                continue
            values = batch.column(names.index(name)).to_pylist()
            for t, value in zip(times, values, strict=True):
                content[chunk.entity_path.lstrip("/")][name][t] = value
    return content
