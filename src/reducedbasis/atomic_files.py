"""Atomic writing: a file appears whole, or not at all.

:func:`atomic_open` is how every file under ``results/`` is written
(:mod:`reducedbasis.io` builds its CSV, text and figure writers on it). It
has a module of its own, free of numpy and pandas, so that the workflow's
notebook runner and index page, which write files but compute nothing, start
without them (half a second per notebook).
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import IO, Any

__all__ = ["PathLike", "atomic_open"]

PathLike = str | os.PathLike[str]


def _current_umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextlib.contextmanager
def atomic_open(path: PathLike, mode: str = "w", **kwargs: Any) -> Iterator[IO[Any]]:
    """Open a temporary file that replaces ``path`` when the block succeeds.

    Parameters
    ----------
    path : path-like
        Destination.  Its parent directories are created if missing.
    mode : {"w", "wb"}
        Text or binary mode.
    **kwargs
        Passed to :func:`open` (e.g. ``encoding``, ``newline``).

    Notes
    -----
    The temporary file is ``.<name>.<random>.tmp`` in the destination's
    directory (same file system, so :func:`os.replace` is atomic).  It is
    flushed and ``fsync``-ed before the rename, gets the permissions a plain
    ``open`` would give, and is removed if the block raises.
    """
    if mode not in {"w", "wb"}:
        raise ValueError(f"mode must be 'w' or 'wb', got {mode!r}")
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    if mode == "w":
        kwargs.setdefault("encoding", "utf-8")
    fd, tmp_name = tempfile.mkstemp(
        dir=target.parent, prefix=f".{target.name}.", suffix=".tmp"
    )
    try:
        with os.fdopen(fd, mode, **kwargs) as handle:
            yield handle
            handle.flush()
            os.fsync(handle.fileno())
        os.chmod(tmp_name, 0o666 & ~_current_umask())
        os.replace(tmp_name, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp_name)
        raise
