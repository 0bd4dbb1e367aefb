"""The checkpoint's state file gives back every array exactly (dtype, shape, bits: a resume
continues bit for bit from it), and a folder checkpointed by an earlier format is refused
with a message that says what to do."""

from __future__ import annotations

import numpy as np
import pytest

from towflight import checkpoint
from towflight.errors import TowflightError


def test_the_state_file_round_trips_every_array_exactly(tmp_path):
    rng = np.random.default_rng(4)
    arrays = {
        "x": rng.normal(size=186),
        "lu": np.asfortranarray(rng.normal(size=(25, 186))),  # written in C order, same values
        "scalar": np.array(-0.0),
        "tiny": np.array([5e-324, np.nan, -np.inf]),
        "counts": np.array([1500, 3, 7], dtype=np.int64),
        "pivots": np.arange(186, dtype=np.int32),
        "stale": np.array(True),
        "empty": np.zeros((0, 3)),
    }
    header = {"format": checkpoint.FORMAT, "files": {"levels": 3, "columns": ["time_s"]}}
    checkpoint.write_state(tmp_path / "state.bin", arrays, header)
    read, read_header = checkpoint.read_state(tmp_path / "state.bin")
    assert read_header == header and read.keys() == arrays.keys()
    for name, value in arrays.items():
        assert read[name].dtype == value.dtype and read[name].shape == value.shape, name
        assert read[name].tobytes() == np.ascontiguousarray(value).tobytes(), name
        assert read[name].flags.writeable


def test_an_earlier_checkpoint_format_is_refused_with_what_to_do(tmp_path):
    (tmp_path / "checkpoint").mkdir()
    np.savez(tmp_path / "checkpoint" / "state.npz", x=np.zeros(3))
    with pytest.raises(TowflightError, match="earlier towflight.*without --resume"):
        checkpoint.load(tmp_path)


def test_a_format_4_checkpoint_is_refused_with_what_to_do(tmp_path):
    """Format 4 held one predictor level (x_previous); format 5 holds the predictor's levels
    (past_level_k): resuming a format-4 state would not continue the run it came from."""
    folder = tmp_path / "checkpoint"
    folder.mkdir()
    header = {"format": 4, "files": {}, "fallbacks": {}, "winch": {}}
    checkpoint.write_state(folder / "state.bin", {"x": np.zeros(3)}, header)
    with pytest.raises(TowflightError, match="format 4.*reads format 5.*without --resume"):
        checkpoint.load(tmp_path)
