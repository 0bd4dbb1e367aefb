"""Where a run writes, checked before it computes anything (a refusal exits 2).

The results folder must be a folder (or creatable as one), writable, and able to hold every
file the run writes there; a recording file (``--rrd``) must not be a folder and its folder
must be writable. A mistake found after an hour of computing would lose the hour.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from towflight.errors import TowflightError
from towflight.results import CABLE_DIR, CHECKPOINT_DIR, RUN_FILES


def _first_existing(path: Path) -> Path:
    probe = path
    while not probe.exists() and probe != probe.parent:
        if probe.is_symlink():  # a dangling link: its target's folder decides
            break
        probe = probe.parent
    return probe


def _check_creatable_folder(path: Path, option: str) -> None:
    """``path`` is a folder, or can be made one: no file on the way, write permission."""
    existing = _first_existing(path)
    if existing.exists() and not existing.is_dir():
        what = "is a file" if existing == path else f"has a file, {existing}, on its way"
        raise TowflightError(f"{option} {path}: {what}; a folder is needed there")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise TowflightError(f"{option} {path}: {existing} is not writable")


def _probe_write(folder: Path, option: str) -> None:
    try:
        with tempfile.NamedTemporaryFile(dir=folder, prefix=".towflight-probe-"):
            pass
    except OSError as exc:
        raise TowflightError(f"{option} {folder}: cannot write there ({exc.strerror})") from None


def check_results_folder(out: Path) -> None:
    """Refuse a results folder the run could not write (before creating anything)."""
    out = Path(out)
    _check_creatable_folder(out, "--out")
    if out.is_dir():
        for name in RUN_FILES:
            if (out / name).is_dir():
                raise TowflightError(f"--out {out}: {out / name} is a folder, where a file goes")
        for name in (CABLE_DIR, CHECKPOINT_DIR):
            if (out / name).exists() and not (out / name).is_dir():
                raise TowflightError(f"--out {out}: {out / name} is a file, where a folder goes")
        _probe_write(out, "--out")


def check_recording_file(rrd: Path) -> None:
    """Refuse a recording path that is a folder, or whose folder cannot be written."""
    rrd = Path(rrd)
    if rrd.is_dir():
        raise TowflightError(f"--rrd {rrd}: is a folder; give a file name, e.g. {rrd / 'run.rrd'}")
    if rrd.exists() and not os.access(rrd, os.W_OK):
        raise TowflightError(f"--rrd {rrd}: the file is not writable")
    _check_creatable_folder(rrd.parent, "--rrd")
    if rrd.parent.is_dir():
        _probe_write(rrd.parent, "--rrd")
