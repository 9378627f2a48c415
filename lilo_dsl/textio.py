"""Reading input files with a size bound and writing files in place safely.

Every input lilo parses (programs, scene manifests, skill libraries, checkpoint descriptions) is read
through :func:`read_text`: only regular files, opened without blocking (a FIFO with no writer is
refused, not waited on), and at most :data:`MAX_INPUT_BYTES` (``/dev/zero`` is refused, not read until
memory runs out). Files rewritten in place (``lilo fmt --write``, ``lilo check --fix``) go through
:func:`write_text_atomic`, which keeps the file's mode and writes through a symbolic link to its target.
"""

from __future__ import annotations

import errno
import os
import stat
import tempfile
from pathlib import Path

MAX_INPUT_BYTES = 4 * 2**20
"""Largest input file lilo reads (4 MiB; the largest shipped input is a few kilobytes)."""

_KINDS = {
    stat.S_IFDIR: (errno.EISDIR, "it is a directory"),
    stat.S_IFIFO: (errno.EINVAL, "it is a FIFO, not a regular file"),
    stat.S_IFCHR: (errno.EINVAL, "it is a character device, not a regular file"),
    stat.S_IFBLK: (errno.EINVAL, "it is a block device, not a regular file"),
    stat.S_IFSOCK: (errno.EINVAL, "it is a socket, not a regular file"),
}


def read_bytes(path: Path, limit: int = MAX_INPUT_BYTES) -> bytes:
    """The bytes of the regular file at ``path``, at most ``limit`` of them.

    Raises:
        OSError: the file cannot be opened, is not a regular file, or is larger than ``limit`` (its
            ``strerror`` says which, in words a user can act on).
    """
    fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    try:
        info = os.fstat(fd)
        kind = stat.S_IFMT(info.st_mode)
        if kind != stat.S_IFREG:
            code, why = _KINDS.get(kind, (errno.EINVAL, "it is not a regular file"))
            raise OSError(code, why, str(path))
        if info.st_size > limit:
            raise OSError(errno.EFBIG, f"it is larger than the limit of {limit} bytes", str(path))
        os.set_blocking(fd, True)
        chunks: list[bytes] = []
        size = 0
        while size <= limit:  # the size can change after fstat: the bound holds on what is read
            chunk = os.read(fd, min(1 << 20, limit + 1 - size))
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
        if size > limit:
            raise OSError(errno.EFBIG, f"it is larger than the limit of {limit} bytes", str(path))
        return b"".join(chunks)
    finally:
        os.close(fd)


def read_text(path: Path, limit: int = MAX_INPUT_BYTES) -> str:
    """The UTF-8 text of the regular file at ``path`` (see :func:`read_bytes`).

    Raises:
        OSError: as :func:`read_bytes`.
        UnicodeDecodeError: the file is not UTF-8.
    """
    return read_bytes(path, limit).decode("utf-8")


def write_text_atomic(path: Path, text: str) -> None:
    """Replace the file at ``path`` with ``text``: all of it or none, with the file's mode kept.

    A symbolic link is followed: its target is replaced and the link stays a link. The new content is
    written to a temporary file beside the target, synced, given the target's permission bits, then
    renamed over it, so a crash leaves the old file or the new one, never half of either.

    Raises:
        OSError: the target cannot be read or written.
    """
    target = Path(os.path.realpath(path))
    mode = stat.S_IMODE(os.stat(target).st_mode)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", dir=target.parent)
    try:
        os.fchmod(fd, mode)
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
