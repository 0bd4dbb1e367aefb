"""The Python API in one script: the level turn on a 600 m cable, run, read back, summed up.

    python docs/examples/api_example.py runs/api-example          # 60 s of flight
    python docs/examples/api_example.py runs/api-example 10       # a 10 s run

It prints the aircraft-end tension at the start and at the end and the tension along the cable
at the end, and checks that the folder read back holds what the run returned.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

import towflight

SCENARIO = Path(__file__).resolve().parents[2] / "scenarios" / "level-turn.toml"


def main(out: Path, duration_s: float = 60.0) -> towflight.Results:
    scenario = towflight.load_scenario(
        SCENARIO, overrides={"cable.length_m": 600.0, "duration_s": duration_s}
    )
    results = towflight.run(scenario, out=out)
    if not results.completed:
        raise SystemExit(f"the run failed: {results.message}")

    ts = results.timeseries  # pandas DataFrame, the columns of timeseries.csv
    first, last = ts.iloc[0], ts.iloc[-1]
    print(f"{scenario['name']}: {len(ts)} levels to t = {last.time_s:g} s")
    print(
        f"tension, aircraft end: {first.tension_aircraft_end_N:.0f} N at t = 0, "
        f"{last.tension_aircraft_end_N:.0f} N at the end"
    )
    # the per-node fields: (levels, nodes) arrays, node 0 at the body end
    tension = results.tension[-1, : results.node_count[-1]]
    print(f"tension along the cable at the end: {tension.min():.0f} to {tension.max():.0f} N")

    again = towflight.load_results(out)  # the same Results, read from the folder
    assert again.timeseries.equals(ts)
    assert np.array_equal(again.position, results.position, equal_nan=True)
    print(f"results in {out}: {again.summary['steps']} steps in {again.summary['wall_time_s']} s")
    return results


if __name__ == "__main__":
    if not 2 <= len(sys.argv) <= 3:
        raise SystemExit(__doc__)
    main(Path(sys.argv[1]), *(float(a) for a in sys.argv[2:]))
