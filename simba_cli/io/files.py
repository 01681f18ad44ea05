"""Atomic file output: write to a temporary file beside the target, then rename over it.

A reader (or an interrupted run) never sees a half-written plan, table or schema. `check_writable` and
`check_writable_dir` tell before any work starts whether an output can be written at all."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from simba_cli.errors import SpecError


def check_writable(path: str | Path, option: str) -> None:
    """SpecError (naming `option`) unless a file can be written at `path`: it is not a directory, no part of
    its folder is a regular file, and the nearest existing folder takes a new file (probed by creating and
    removing one, which also catches read-only file systems and running as root)."""
    path = Path(path)
    if path.is_dir():
        raise SpecError("is a directory; give a file name", file=str(path), field=option)
    _check_folder(path.parent, path, option)


def check_writable_dir(path: str | Path, option: str) -> None:
    """SpecError (naming `option`) unless `path` is, or can be created as, a folder that takes new files."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise SpecError("is a file, not a folder", file=str(path), field=option)
    _check_folder(path, path, option)


def _check_folder(folder: Path, target: Path, option: str) -> None:
    existing = folder
    while not existing.exists():
        if existing.is_symlink():
            raise SpecError(f"{existing} is a broken symbolic link", file=str(target), field=option)
        if existing.parent == existing:
            break
        existing = existing.parent
    if not existing.is_dir():
        raise SpecError(f"cannot be written: {existing} is a file, not a folder", file=str(target), field=option)
    try:
        fd, probe = tempfile.mkstemp(prefix=".simba-probe-", dir=existing)
    except OSError as err:
        raise SpecError(
            f"cannot be written: no new file can be made in {existing} ({err.strerror or err})",
            file=str(target),
            field=option,
        ) from None
    os.close(fd)
    os.unlink(probe)


def atomic_write_bytes(path: str | Path, data: bytes) -> Path:
    """Write `data` to `path` atomically (same-directory temp file, fsync, os.replace); SpecError naming the
    file when the system refuses (a directory in the way, no permission, a full disk).

    A symbolic link is followed (its target is replaced, the link kept); a path that is not a regular file
    (/dev/null, /dev/stdout, a named pipe) is written in place, since renaming over it would replace the
    device or pipe itself."""
    given = Path(path)
    path = given.resolve() if given.is_symlink() else given
    if path.exists() and not path.is_file() and not path.is_dir():
        try:
            with open(path, "wb") as fh:
                fh.write(data)
        except OSError as err:
            raise SpecError(f"cannot write: {err.strerror or err}", file=str(given)) from None
        return given
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    except OSError as err:
        raise SpecError(f"cannot write: {err.strerror or err}", file=str(path)) from None
    try:
        # mkstemp creates the file private (0600); give it the mode a plain open() would (0666 less umask).
        os.fchmod(fd, 0o666 & ~_umask())
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except OSError as err:
        Path(tmp).unlink(missing_ok=True)
        raise SpecError(f"cannot write: {err.strerror or err}", file=str(given)) from None
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return given


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def atomic_write_text(path: str | Path, text: str) -> Path:
    """Write `text` (UTF-8) to `path` atomically."""
    return atomic_write_bytes(path, text.encode("utf-8"))
