"""On-disk cache of the contact tables (``geometry.py``, ``branches.py``), shared by processes.

A table is stored once per key and read back by every later process (CLI calls, node starts,
test and ensemble workers) instead of being rebuilt (seconds: docs/contact_geometry.md,
"Table cache"). The key is the profile pair's content hash, the table's settings (steps,
ranges, thresholds) and :func:`format_key`: a hash of the source of every module of this
package (the table-building code and its layout live here) and of the numpy, scipy, numba and
Python versions and the machine. Any edit of that code changes the key, so a stored table
cannot outlive the code that built it (an explicit format number could, when someone forgets
to bump it); the price is a rebuild after edits that would not have changed the table.

Location: ``$WHEELCLIMB_CACHE_DIR`` if set (empty or ``off``: no cache), else
``$XDG_CACHE_HOME/wheelclimb``, else ``~/.cache/wheelclimb``. One ``.npz`` file a table
(numpy's zip, uncompressed: compression halves the rig's branch tables (129 MB) but costs
more time than the load; CRC-32 checked on reading), written to a temporary file and renamed
into place (``os.replace``), so a killed process or processes writing at once never leave a
half file. A file that cannot be read, or whose stored key is not the one asked for, is
rebuilt and rewritten with a :class:`TableCacheWarning`; so is a table when the directory
cannot be written (then it is only not stored). Reading a file refreshes its time; whenever a
table is written, table files unused for ``UNUSED_DAYS`` (older code, other steps or pairs)
and temporary files a killed writer left are removed, so the directory does not grow without
bound. Only file names of this module's pattern are ever removed.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import json
import os
import platform
import re
import sys
import tempfile
import time
import warnings
import zipfile
import zlib
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path
from typing import TypeVar

import numba
import numpy as np
import scipy

CACHE_DIR_ENV = "WHEELCLIMB_CACHE_DIR"
_DISABLED = ("", "off")
UNUSED_DAYS = 30.0
_ORPHAN_S = 3600.0  # a temporary file this old was left by a killed writer (writes take < 1 s)
_FILE_NAME = re.compile(r"[a-z]+-[0-9a-f]{32}\.npz|(?P<temporary>\.[a-z]+-[0-9a-f]{32}-\w+\.tmp)")
_KEY_ENTRY = "__key__"
_TYPES_ENTRY = "__types__"
# Attribute types a stored table may hold, and how each comes back exactly (float64 bits).
_DECODE: dict[str, Callable[[np.ndarray], object]] = {
    "ndarray": lambda a: a,
    "float": float,
    "float64": np.float64,
    "tuple": lambda a: tuple(float(v) for v in a),
}

T = TypeVar("T")


class TableCacheWarning(UserWarning):
    """A cached table could not be read (rebuilt) or written (kept in memory only)."""


def cache_dir() -> Path | None:
    """The cache directory from the environment (module docstring); None when disabled."""
    chosen = os.environ.get(CACHE_DIR_ENV)
    if chosen is not None:
        return None if chosen.strip().lower() in _DISABLED else Path(chosen).expanduser()
    xdg = os.environ.get("XDG_CACHE_HOME", "")
    if os.path.isabs(xdg):  # the XDG spec: relative paths are to be ignored
        return Path(xdg) / "wheelclimb"
    try:
        return Path.home() / ".cache" / "wheelclimb"
    except RuntimeError:  # no home directory: no cache
        return None


def source_key(sources: Iterable[Path]) -> str:
    """SHA-256 of the files' names and contents (in name order) and of the libraries."""
    digest = hashlib.sha256()
    for path in sorted(sources, key=lambda p: p.name):
        digest.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    versions = (np.__version__, scipy.__version__, numba.__version__, sys.version)
    digest.update(repr((*versions, platform.machine())).encode())
    return digest.hexdigest()


@functools.cache
def format_key() -> str | None:
    """The format/version part of every key: :func:`source_key` of this package's modules;
    None (no cache) when they cannot be read as files (a zipped install)."""
    sources = list(Path(__file__).parent.glob("*.py"))
    return source_key(sources) if Path(__file__) in sources else None


def load_or_build(
    kind: str,
    settings: Mapping[str, str | float | None],
    build: Callable[[], T],
    restore: Callable[[dict[str, object]], T],
) -> T:
    """The table of ``kind`` for ``settings``: read from the cache, else built and stored.

    ``build()`` makes the table; its attributes (arrays, floats, tuples of floats) but those
    its class names in ``NOT_STORED`` are stored; ``restore(attributes)`` makes a table of them.
    """
    directory = cache_dir()
    if directory is None or format_key() is None:
        return build()
    key = json.dumps({"kind": kind, **settings, "format": format_key()}, sort_keys=True)
    path = directory / f"{kind}-{hashlib.sha256(key.encode()).hexdigest()[:32]}.npz"
    state = _read(path, key)
    if state is not None:
        with contextlib.suppress(OSError):  # gone meanwhile, or a read-only cache
            os.utime(path)  # in use: kept by _prune
        return restore(state)
    table = build()
    if _write(path, key, {k: v for k, v in vars(table).items() if k not in type(table).NOT_STORED}):
        _prune(directory)
    return table


def _read(path: Path, key: str) -> dict[str, object] | None:
    try:
        with path.open("rb") as handle, np.load(handle, allow_pickle=False) as data:
            stored_key = str(data[_KEY_ENTRY])
            if stored_key != key:
                raise ValueError("it holds a table of another key")
            types = json.loads(str(data[_TYPES_ENTRY]))
            return {name: _DECODE[kind](data[name]) for name, kind in types.items()}
    except (FileNotFoundError, NotADirectoryError):
        return None
    except (
        OSError,
        ValueError,
        TypeError,
        KeyError,
        EOFError,
        zipfile.BadZipFile,
        zlib.error,
    ) as error:
        warnings.warn(
            f"contact table cache {path} unreadable ({error}): rebuilding it",
            TableCacheWarning,
            stacklevel=4,
        )
        return None


def _encode(name: str, value: object) -> tuple[str, np.ndarray]:
    if isinstance(value, np.ndarray):
        return "ndarray", value
    if isinstance(value, np.float64):
        return "float64", np.asarray(value)
    if isinstance(value, float):
        return "float", np.asarray(value)
    if isinstance(value, tuple) and all(isinstance(v, float) for v in value):
        return "tuple", np.asarray(value, dtype=float)
    raise TypeError(f"table attribute {name!r} of type {type(value).__name__} cannot be stored")


def _write(path: Path, key: str, state: Mapping[str, object]) -> bool:
    encoded = {name: _encode(name, value) for name, value in state.items()}
    arrays = {name: array for name, (_, array) in encoded.items()}
    types = json.dumps({name: kind for name, (kind, _) in encoded.items()})
    temporary = None
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(
            dir=path.parent, prefix=f".{path.stem}-", suffix=".tmp", delete=False
        ) as handle:
            temporary = Path(handle.name)
            np.savez(
                handle, **arrays, **{_KEY_ENTRY: np.asarray(key), _TYPES_ENTRY: np.asarray(types)}
            )
        temporary.chmod(0o644)  # as any cache file (the temporary file's own mode is 0600)
        os.replace(temporary, path)
        return True
    except OSError as error:
        warnings.warn(
            f"contact table cache {path} not written ({error}); {CACHE_DIR_ENV}=<dir> moves "
            f"the cache, {CACHE_DIR_ENV}=off turns it off",
            TableCacheWarning,
            stacklevel=4,
        )
        if temporary is not None:
            temporary.unlink(missing_ok=True)
        return False


def _prune(directory: Path) -> None:
    """Remove this module's files unused for UNUSED_DAYS, and temporary ones of killed writers."""
    now = time.time()
    for path in directory.iterdir():
        match = _FILE_NAME.fullmatch(path.name)
        if match is None:
            continue
        limit_s = _ORPHAN_S if match["temporary"] else UNUSED_DAYS * 86400.0
        with contextlib.suppress(OSError):  # removed meanwhile by another process
            if now - path.stat().st_mtime > limit_s:
                path.unlink()
