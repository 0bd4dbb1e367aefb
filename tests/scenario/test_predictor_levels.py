"""The predictor's levels through a payout (node insertions) and through a checkpoint.

The loop keeps the last levels on the current mesh for the predictor (simulation/predictor.py):
after the winch inserts a node they start again, and they grow back to ``predictor.LEVELS``.
A resumed run continues bit for bit only if the checkpoint carries them: a resume from a
checkpoint that lost the older one ends with other numbers (within the solver's tolerance).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from test_streaming import PAYOUT, folder_files, stop_at  # beside this file

from towflight import assemble, checkpoint
from towflight import scenario as scenario_io
from towflight.results import load_timeseries
from towflight.runner import run_scenario
from towflight.simulation import Run, predictor

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"


def _payout() -> dict:
    return scenario_io.load(SCENARIOS / "paper-1-circle-payout.toml", PAYOUT)


def test_the_levels_start_again_after_a_node_is_inserted():
    sc = _payout()
    seen: list[tuple[int, int, int]] = []  # (step, nodes, levels)

    def check(run: Run) -> None:
        for level in run.past_levels:
            assert level.shape == run.x.shape  # only levels of the current mesh
        seen.append((run.steps_done, run.system.nodes, len(run.past_levels)))

    outcome = Run(assemble.simulation(sc), on_output=check, keep_records=False).run()
    assert outcome.status == "completed", outcome.message
    inserted = [k for k in range(1, len(seen)) if seen[k][1] != seen[k - 1][1]]
    assert inserted  # the payout inserts a node within the run
    since = 0
    for k, (step, _, levels) in enumerate(seen[1:], start=1):
        since = 0 if k in inserted else since + 1
        assert levels == min(since, predictor.LEVELS), (step, levels)


def test_a_resume_needs_the_levels_the_checkpoint_carries(tmp_path, monkeypatch):
    sc = _payout()
    reference, resumed = tmp_path / "reference", tmp_path / "resumed"
    assert run_scenario(assemble.simulation(sc), sc, reference).status == "completed"
    level = 40  # past the insertions, levels full
    run_scenario(assemble.simulation(sc), sc, resumed, [stop_at(level)], flush_seconds=0.0)
    state = checkpoint.load(resumed)[0]
    assert len(state.past_levels) == predictor.LEVELS
    assert run_scenario(assemble.simulation(sc), sc, resumed, resume=True).status == "completed"
    assert folder_files(resumed) == folder_files(reference)

    # the same resume from a checkpoint that lost the older level differs
    lossy = tmp_path / "lossy"
    run_scenario(assemble.simulation(sc), sc, lossy, [stop_at(level)], flush_seconds=0.0)
    load = checkpoint.load

    def lose_older_level(out):
        state, *rest = load(out)
        state.past_levels = state.past_levels[:1]
        return (state, *rest)

    monkeypatch.setattr(checkpoint, "load", lose_older_level)
    assert run_scenario(assemble.simulation(sc), sc, lossy, resume=True).status == "completed"
    a = load_timeseries(reference)["tension_aircraft_end_N"]
    b = load_timeseries(lossy)["tension_aircraft_end_N"]
    assert not np.array_equal(a, b)
    np.testing.assert_allclose(a, b, rtol=1e-6)  # the same run, to the solver's tolerance
