"""Stale compiled kernels: numba's on-disk cache cleared when any kernel source has changed.

numba (``cache=True``) keys a cached kernel on its own source file only (its modification
time and size). A kernel that calls a kernel of another module has that callee compiled
into it, so after the callee's file changes (a ``git pull``, an edit in an editable
install) the caller's cache still loads and runs the old callee: silently wrong results,
seen in round 5 (docs/performance.md). numba has no notion of the dependency, so this module
keys the whole package's caches on every kernel source at once: it keeps a stamp of the
kernel files (their paths, sizes, modification times and content hashes) beside the caches,
and when any file's content differs from its stamp it deletes every cached kernel of the
package, which numba then compiles again (about 45 s of CPU, as after an install).

The check runs once per process, at ``import towflight``, before any kernel is loaded. When
the stamp matches (every run but the first after a change) it costs one small file read and a
``stat`` of each kernel file, and imports nothing. A file whose time changed but whose content
did not (a checkout of the same commit) only refreshes the stamp.

Where the caches are: numba's in-tree ``__pycache__`` beside each source (the package's folder
is writable: a checkout or an editable install), or under ``NUMBA_CACHE_DIR`` when that is
set (then numba keeps them in a sub-folder per source folder, found through numba's own
locator). A package whose folder is read-only and with no ``NUMBA_CACHE_DIR`` keeps numba's
per-user cache, which this check leaves alone: a wheel install writes every source anew, so
each kernel file's own time changes and numba's per-file check suffices there.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

#: the stamp's file name, in the package's own cache folder
STAMP_NAME = "towflight-kernel-sources.json"
#: a source is a kernel source if it mentions numba (a ``from numba import njit``)
_KERNEL_MARK = b"numba"


def _kernel_sources(package: Path) -> list[Path]:
    """The package's Python files that use numba (the symlinked data folders left out)."""
    found = []
    for folder, subfolders, files in os.walk(package):
        subfolders[:] = [name for name in subfolders if name != "__pycache__"]
        for name in files:
            if name.endswith(".py"):
                path = Path(folder) / name
                if _KERNEL_MARK in path.read_bytes():
                    found.append(path)
    return sorted(found)


def _content_hash(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _stamp_of(package: Path, sources: list[Path]) -> dict[str, list]:
    """{relative path: [size, mtime_ns, sha256]} of each source."""
    stamp = {}
    for path in sources:
        status = path.stat()
        stamp[path.relative_to(package).as_posix()] = [
            status.st_size,
            status.st_mtime_ns,
            _content_hash(path),
        ]
    return stamp


def _unchanged_on_disk(package: Path, stamp: dict[str, list]) -> bool:
    """Whether every stamped file still has its stamped size and time (no file read)."""
    for relative, (size, mtime_ns, _) in stamp.items():
        try:
            status = (package / relative).stat()
        except OSError:
            return False
        if status.st_size != size or status.st_mtime_ns != mtime_ns:
            return False
    return True


def _same_content(package: Path, stamp: dict[str, list], sources: list[Path]) -> bool:
    """Whether the kernel files are the stamped ones with the stamped contents."""
    relatives = {path.relative_to(package).as_posix() for path in sources}
    if relatives != set(stamp):
        return False
    return all(_content_hash(package / rel) == entry[2] for rel, entry in stamp.items())


def _cache_folders(package: Path, sources: list[Path]) -> set[Path]:
    """The folders numba keeps these sources' caches in."""
    folders = {path.parent / "__pycache__" for path in sources}
    if os.environ.get("NUMBA_CACHE_DIR"):
        # numba's own locator names the sub-folder it mirrors each source folder into
        from numba.core.caching import UserProvidedCacheLocator

        for path in sources:
            locator = UserProvidedCacheLocator.from_function(_kernel_sources, str(path))
            if locator is not None:
                folders.add(Path(locator.get_cache_path()))
    return folders


def _delete_cached_kernels(package: Path, sources: list[Path]) -> int:
    """Delete the cached kernels (index ``.nbi`` and data ``.nbc``) of ``sources``; numba
    treats a missing file as a cache miss, also in a process loading it meanwhile."""
    modules = {path.stem for path in sources}
    deleted = 0
    for folder in _cache_folders(package, sources):
        if not folder.is_dir():
            continue
        for cached in folder.iterdir():
            # numba's names: <module>.<function>-<line>.py<version>[.<n>].nb[ic]
            if cached.suffix in (".nbi", ".nbc") and cached.name.split(".")[0] in modules:
                try:
                    cached.unlink()
                    deleted += 1
                except FileNotFoundError:
                    pass  # another process deleted it first
    return deleted


def _stamp_path(package: Path) -> Path:
    root = os.environ.get("NUMBA_CACHE_DIR")
    if root:
        # one stamp per package folder (two checkouts may share the cache folder)
        key = hashlib.sha256(str(package.resolve()).encode()).hexdigest()[:16]
        return Path(root) / f"towflight-{key}-kernel-sources.json"
    return package / "__pycache__" / STAMP_NAME


def ensure_fresh(package: Path) -> int | None:
    """Delete the package's cached kernels if any kernel source changed since the stamp.

    Returns the number of cache files deleted (0 when only the stamp was written or
    refreshed), or None when the stamp matched (the common case: nothing read but the stamp)
    or the cache folder is not writable (nothing to keep current there).
    """
    stamp_path = _stamp_path(package)
    existing = stamp_path.parent
    while not existing.exists() and existing != existing.parent:
        existing = existing.parent  # a NUMBA_CACHE_DIR not made yet: where it would be made
    if not os.access(existing, os.W_OK):
        return None  # numba keeps a read-only package's caches elsewhere (see above)
    try:
        stamp = json.loads(stamp_path.read_text())
    except (OSError, ValueError):
        stamp = None
    if isinstance(stamp, dict) and _unchanged_on_disk(package, stamp):
        return None
    sources = _kernel_sources(package)
    deleted = 0
    if not (isinstance(stamp, dict) and _same_content(package, stamp, sources)):
        deleted = _delete_cached_kernels(package, sources)
    try:
        stamp_path.parent.mkdir(parents=True, exist_ok=True)
        temporary = stamp_path.with_name(f"{stamp_path.name}.{os.getpid()}")
        temporary.write_text(json.dumps(_stamp_of(package, sources)))
        temporary.replace(stamp_path)  # whole or not at all, for a process reading it now
    except OSError:
        return None
    return deleted
