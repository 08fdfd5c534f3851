"""Reading input files safely: bounded in size, regular files only, and (for the service)
confined to one folder.

Every data file the flight core reads (vehicle JSON, motor curves, drag and RASAero tables,
climatologies, GRAM profiles) goes through :func:`read_text_bounded` or
:func:`read_bytes_bounded`: a device such as ``/dev/zero`` or a FIFO would otherwise be read
forever (or block), and a huge file would exhaust a worker's memory. The check is made on the
opened descriptor (``fstat``), so a file swapped between a check and the read cannot slip through.

:func:`confined_file` is how the service resolves a name a user gave (``"my_site.json"``) inside
a campaign's own files folder: absolute paths, ``..``, and symbolic links leading out of the
folder are refused the same way as a missing file, so an answer never tells whether some path on
the server exists.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path, PurePosixPath, PureWindowsPath

__all__ = [
    "CLIMATOLOGY_MAX_BYTES",
    "MOTOR_FILE_MAX_BYTES",
    "PROFILE_FILE_MAX_BYTES",
    "TABLE_FILE_MAX_BYTES",
    "VEHICLE_FILE_MAX_BYTES",
    "FileReadError",
    "confined_file",
    "read_bytes_bounded",
    "read_text_bounded",
]

# Limits per kind of file: generous for real data (a RASP curve is a few kB, a RASAero export or
# a climatology some 100 kB, a GRAM database of a thousand profiles some tens of MB), small
# enough that one file cannot take a worker's memory.
VEHICLE_FILE_MAX_BYTES = 16 * 2**20
MOTOR_FILE_MAX_BYTES = 8 * 2**20
TABLE_FILE_MAX_BYTES = 16 * 2**20
CLIMATOLOGY_MAX_BYTES = 16 * 2**20
PROFILE_FILE_MAX_BYTES = 128 * 2**20


class FileReadError(ValueError):
    """A file that cannot be read: missing, not a regular file, or over its size limit."""


def read_bytes_bounded(path: str | Path, max_bytes: int, what: str = "file") -> bytes:
    """The content of the regular file ``path``, at most ``max_bytes`` long.

    Raises :class:`FileReadError` (its message names ``what`` and the path) when the file cannot be
    opened, is not a regular file (a directory, a device such as ``/dev/zero``, a FIFO or a
    socket), or is longer than ``max_bytes``. The file is opened non-blocking (a FIFO without a
    writer would otherwise block) and checked on its descriptor; at most ``max_bytes + 1`` bytes
    are read, so a file that grows while it is read is refused too.
    """
    p = Path(path)
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0)
    try:
        fd = os.open(p, flags)
    except OSError as exc:
        raise FileReadError(f"cannot read {what} {str(p)!r}: {exc.strerror}") from None
    try:
        mode = os.fstat(fd).st_mode
        if not stat.S_ISREG(mode):
            kind = "a directory" if stat.S_ISDIR(mode) else "a device, pipe or socket"
            raise FileReadError(f"{what} {str(p)!r} is not a regular file ({kind})")
        chunks: list[bytes] = []
        size = 0
        while size <= max_bytes:
            chunk = os.read(fd, min(1 << 20, max_bytes + 1 - size))
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
    except OSError as exc:
        raise FileReadError(f"cannot read {what} {str(p)!r}: {exc.strerror}") from None
    finally:
        os.close(fd)
    if size > max_bytes:
        raise FileReadError(f"{what} {str(p)!r} is larger than the limit of {max_bytes} bytes")
    return b"".join(chunks)


def read_text_bounded(
    path: str | Path, max_bytes: int, what: str = "file", encoding: str = "utf-8"
) -> str:
    """:func:`read_bytes_bounded` decoded as ``encoding`` (``utf-8-sig`` drops a BOM); bytes
    that do not decode raise :class:`FileReadError` naming the byte offset."""
    data = read_bytes_bounded(path, max_bytes, what)
    try:
        return data.decode(encoding)
    except UnicodeDecodeError as exc:
        raise FileReadError(
            f"{what} {Path(path).name!r} is not {encoding} text (byte {exc.start})"
        ) from None


def confined_file(name: object, folder: str | Path) -> Path | None:
    """``folder / name`` resolved, if ``name`` is a relative path to a regular file inside
    ``folder``; else None.

    None for anything else, whatever the reason: not a non-empty string, a NUL character, an
    absolute path (POSIX or Windows, drive letters included), a ``..`` component, a path whose
    symbolic links lead out of ``folder``, a missing file or one that is not a regular file.
    Callers report every None with one message, so that it reveals nothing about the server's
    files outside the folder.
    """
    if not isinstance(name, str) or not name or "\x00" in name or len(name) > 1000:
        return None
    posix = PurePosixPath(name.replace("\\", "/"))
    if posix.is_absolute() or PureWindowsPath(name).anchor or ".." in posix.parts:
        return None
    try:
        root = Path(folder).resolve(strict=True)
        target = (root / posix).resolve(strict=True)
    except (OSError, RuntimeError):  # missing, or a symlink loop
        return None
    if not target.is_relative_to(root) or target == root:
        return None
    try:
        if not stat.S_ISREG(target.stat().st_mode):
            return None
    except OSError:
        return None
    return target
