"""cable/'s .npz files laid out in one pass (results/npz.py) have the bytes of the archive
``zipfile`` writes member by member (the writer of rounds 1-4), for every shape and dtype a
part or chunk holds, strided views included; ``numpy.load`` reads them back exactly."""

from __future__ import annotations

import zipfile

import numpy as np
import pytest

from towflight.results import npz


def by_zipfile(path, arrays):
    """The reference: zipfile, member by member, as rounds 1-4 wrote cable/."""
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_STORED) as archive:
        for name, value in arrays.items():
            info = zipfile.ZipInfo(f"{name}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            with archive.open(info, "w", force_zip64=True) as member:
                np.lib.format.write_array(member, np.ascontiguousarray(value), allow_pickle=False)


def level_arrays(levels: int, width: int, seed: int) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    tables = rng.normal(size=(levels, width + 2, 13))[:, :width]  # strided, as the writer's
    tables[:, width // 2 :, 4] = np.nan
    return {
        "time_s": np.arange(levels) * 0.1,
        "node_count": np.full(levels, width, dtype=np.int64),
        "arc_length_m": tables[:, :, 0],
        "position_m": tables[:, :, 1:4],
        "tension_N": tables[:, :, 4],
        "velocity_m_s": tables[:, :, 10:13],
    }


@pytest.mark.parametrize("scratch", [None, "room", "short"])
@pytest.mark.parametrize(("levels", "width"), [(1, 3), (7, 31), (120, 81), (0, 5), (3, 1)])
def test_the_archive_has_zipfiles_bytes_and_reads_back(tmp_path, levels, width, scratch):
    """With or without a scratch buffer for the strided views (room for all, or for some:
    the rest copied into new arrays)."""
    arrays = level_arrays(levels, width, seed=levels + width)
    room = {None: 0, "room": levels * width * 13, "short": levels * width * 4}[scratch]
    buffer = None if scratch is None else np.full(room, np.nan)
    npz.write_npz(tmp_path / "fast.npz", arrays, buffer)
    by_zipfile(tmp_path / "reference.npz", arrays)
    assert (tmp_path / "fast.npz").read_bytes() == (tmp_path / "reference.npz").read_bytes()
    assert not (tmp_path / "fast.npz.tmp").exists()
    with np.load(tmp_path / "fast.npz") as back:  # zipfile checks each member's CRC
        assert list(back.keys()) == list(arrays)
        for name, value in arrays.items():
            np.testing.assert_array_equal(back[name], value)
            assert back[name].dtype == value.dtype


def test_an_archive_past_zips_32_bit_limits_is_left_to_zipfile(tmp_path, monkeypatch):
    """Past 2 GiB the archive needs zip64 records: zipfile writes it (here the limit is
    lowered so that a small archive takes that path)."""
    arrays = level_arrays(5, 9, seed=1)
    monkeypatch.setattr(npz.zipfile, "ZIP64_LIMIT", 1000)
    npz.write_npz(tmp_path / "large.npz", arrays)
    monkeypatch.undo()
    npz.write_npz(tmp_path / "small.npz", arrays)
    # zip64 records written (the fast layout has none)
    assert (tmp_path / "large.npz").read_bytes() != (tmp_path / "small.npz").read_bytes()
    with np.load(tmp_path / "large.npz") as back:
        np.testing.assert_array_equal(back["position_m"], arrays["position_m"])
