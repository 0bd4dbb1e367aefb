"""The package-wide check of numba's kernel cache (towflight/kernel_cache.py): a change to any
kernel source clears every cached kernel, so a caller never runs a callee's old code."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from towflight import kernel_cache

REPO = Path(__file__).resolve().parents[2]


def _fake_caches(package: Path) -> list[Path]:
    """Files named as numba names its caches, for the two kernel modules, and one other file."""
    cache = package / "__pycache__"
    cache.mkdir(exist_ok=True)
    names = ["callee.value-3.py311.nbi", "callee.value-3.py311.1.nbc", "caller.twice-4.py311.nbi"]
    made = [cache / name for name in names]
    for path in made:
        path.write_bytes(b"cached")
    (cache / "plain.cpython-311.pyc").write_bytes(b"bytecode")
    return made


@pytest.fixture
def package(tmp_path, monkeypatch):
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    root = tmp_path / "pkg"
    root.mkdir()
    (root / "callee.py").write_text("from numba import njit\n# value 1\n")
    (root / "caller.py").write_text("from numba import njit\nfrom pkg.callee import value\n")
    (root / "plain.py").write_text("x = 1\n")
    return root


def test_the_first_check_clears_caches_made_without_a_stamp(package):
    made = _fake_caches(package)
    assert kernel_cache.ensure_fresh(package) == len(made)
    assert not any(path.exists() for path in made)
    assert (package / "__pycache__" / "plain.cpython-311.pyc").exists()  # not numba's


def test_a_matching_stamp_keeps_the_caches(package):
    kernel_cache.ensure_fresh(package)
    made = _fake_caches(package)
    assert kernel_cache.ensure_fresh(package) is None
    assert all(path.exists() for path in made)


def test_a_new_time_on_the_same_content_only_refreshes_the_stamp(package):
    kernel_cache.ensure_fresh(package)
    made = _fake_caches(package)
    callee = package / "callee.py"
    status = callee.stat()
    os.utime(callee, ns=(status.st_atime_ns, status.st_mtime_ns + 5_000_000_000))
    assert kernel_cache.ensure_fresh(package) == 0
    assert all(path.exists() for path in made)
    assert kernel_cache.ensure_fresh(package) is None  # the refreshed stamp matches


@pytest.mark.parametrize("change", ["edit the callee", "remove the callee"])
def test_a_changed_kernel_source_clears_every_kernel_cache(package, change):
    kernel_cache.ensure_fresh(package)
    made = _fake_caches(package)
    if change == "edit the callee":
        (package / "callee.py").write_text("from numba import njit\n# value 5\n")
    else:
        (package / "callee.py").unlink()
    deleted = kernel_cache.ensure_fresh(package)
    # the caller's cache too, though caller.py did not change: it holds the callee compiled in
    expected = 1 if change == "remove the callee" else len(made)
    assert deleted == expected
    assert not (package / "__pycache__" / "caller.twice-4.py311.nbi").exists()


def test_a_new_kernel_module_alone_clears_nothing(package):
    """A new module has no cache yet, and a kernel calling it must have changed its own file
    to import it: nothing cached can hold its code."""
    kernel_cache.ensure_fresh(package)
    made = _fake_caches(package)
    (package / "third.py").write_text("import numba\n")
    assert kernel_cache.ensure_fresh(package) is None
    assert all(path.exists() for path in made)


def test_a_plain_module_does_not_count(package):
    kernel_cache.ensure_fresh(package)
    made = _fake_caches(package)
    (package / "plain.py").write_text("x = 2\n")
    assert kernel_cache.ensure_fresh(package) is None
    assert all(path.exists() for path in made)


CALLEE = """
from numba import njit


@njit(cache=True)
def value():
    return {value}
"""

CALLER = """
from numba import njit

from pkg.callee import value


@njit(cache=True)
def twice():
    return 2.0 * value()
"""

PROGRAM = """
import sys
from pathlib import Path

sys.path.insert(0, sys.argv[1])
if sys.argv[2] == "check":
    from towflight.kernel_cache import ensure_fresh

    ensure_fresh(Path(sys.argv[1]) / "pkg")
from pkg.caller import twice

print(twice())
"""


@pytest.mark.parametrize("where", ["in-tree", "NUMBA_CACHE_DIR"])
def test_a_caller_runs_the_edited_callee_only_with_the_check(tmp_path, where):
    """numba itself keys the caller's cache on caller.py alone: after an edit of callee.py
    the caller runs the old callee. With the check before the first call it runs the new."""
    package = tmp_path / "pkg"
    package.mkdir()
    (package / "__init__.py").write_text("")
    (package / "callee.py").write_text(textwrap.dedent(CALLEE.format(value="1.0")))
    (package / "caller.py").write_text(textwrap.dedent(CALLER))
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["PYTHONPATH"] = str(REPO)
    if where == "NUMBA_CACHE_DIR":
        env["NUMBA_CACHE_DIR"] = str(tmp_path / "numba-cache")

    def twice(check: str) -> float:
        command = [sys.executable, "-c", PROGRAM, str(tmp_path), check]
        done = subprocess.run(command, env=env, capture_output=True, text=True, check=True)
        return float(done.stdout.strip().splitlines()[-1])

    assert twice("check") == 2.0  # compiled, cached, stamped
    # a new value and a new size, so numba's own check of callee.py sees the change
    (package / "callee.py").write_text(textwrap.dedent(CALLEE.format(value="5.0 + 0.0")))
    stale = twice("no check")
    assert stale == 2.0, "numba now sees the callee's change itself: kernel_cache may go"
    assert twice("check") == 10.0
