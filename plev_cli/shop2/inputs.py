"""Reading one input file whole, bounded: what every reader of plev's files (domains, problems, JSON,
CSV) opens it with.

A regular file or a FIFO (``<(...)``, a pipe) is read, up to MAX_INPUT_BYTES; anything else that
exists — a character or block device such as ``/dev/zero`` or ``/dev/urandom``, a socket — is refused
with :class:`InputRefused` before a byte is read, so no input can make plev read forever.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path
from typing import BinaryIO

from plev_cli import clock

MAX_INPUT_BYTES = 128 * 2**20   # 128 MiB: 3 million facts, or a CSV of 2.5 million rows
READ_CHUNK = 2**20              # bytes read at a time


class InputRefused(ValueError):
    """An input plev does not read: not a regular file or FIFO, or larger than MAX_INPUT_BYTES."""


def _kind(mode: int) -> str:
    if stat.S_ISCHR(mode):
        return "a character device"
    if stat.S_ISBLK(mode):
        return "a block device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


def open_input(path: str | Path) -> BinaryIO:
    """``path`` opened for reading bytes; FileNotFoundError, IsADirectoryError and other OSErrors as
    ``open`` raises them; InputRefused for a device or socket."""
    mode = os.stat(path).st_mode
    if stat.S_ISDIR(mode):
        raise IsADirectoryError(21, "Is a directory", str(path))
    if not (stat.S_ISREG(mode) or stat.S_ISFIFO(mode)):
        raise InputRefused(f"{_kind(mode)}, not a regular file: plev reads only files and FIFOs")
    return open(path, "rb")


def read_input(path: str | Path, limit: int = MAX_INPUT_BYTES) -> bytes:
    """The bytes of ``path`` (at most ``limit``; more is InputRefused)."""
    chunks: list[bytes] = []
    size = 0
    with open_input(path) as stream:   # in chunks: read(limit + 1) would allocate limit + 1 bytes for any file
        while size <= limit and (chunk := stream.read(min(READ_CHUNK, limit + 1 - size))):
            chunks.append(chunk)
            size += len(chunk)
            clock.check()   # a slow FIFO stops at the --time-limit
    data = b"".join(chunks)
    if len(data) > limit:
        raise InputRefused(f"larger than plev's limit of {limit // 2**20} MiB for one input file")
    return data


def read_input_text(path: str | Path, universal_newlines: bool = False) -> str:
    """The UTF-8 text of ``path`` (UnicodeDecodeError if it is not UTF-8); with ``universal_newlines``
    ``\\r\\n`` and a lone ``\\r`` become ``\\n``, as ``Path.read_text`` reads them."""
    text = read_input(path).decode("utf-8")
    return text.replace("\r\n", "\n").replace("\r", "\n") if universal_newlines and "\r" in text else text
