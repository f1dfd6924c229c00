"""Reading the files a user hands hstraj (URDF, joint_limits.yaml, problem files, result
JSON) with bounds on what they may cost: a size cap before anything is read, UTF-8 or a
clear error, no YAML aliases (an alias bomb of 345 bytes expanded to 4 GB), and nesting
deeper than any real file has refused instead of exhausting the stack. Every failure is an
`InvalidArgumentError` naming the file, with a one-line message.
"""

from __future__ import annotations

import json
import os
import stat
import sys
from typing import Any, Callable

from ._errors import invalid, one_line
from ._validate import as_path

#: The largest file hstraj reads: far above any URDF, limits file, problem file or result
#: (the largest public robot descriptions' URDFs are a few hundred kB).
MAX_FILE_BYTES = 32 * 1024 * 1024


def read_bytes(path, quantity: str) -> bytes:
    """The bytes of the file `path` (the input `quantity`), at most `MAX_FILE_BYTES`. A
    file that cannot be opened raises its `OSError` (it names the path); a path that is not
    a str or os.PathLike raises `ArgumentTypeError`."""
    path = as_path(quantity, path)
    # A named pipe would block the read until something writes to it, a device would feed
    # it forever: only regular files (os.stat follows symbolic links) are read.
    if not stat.S_ISREG(os.stat(path).st_mode):
        raise invalid(f"{path}: not a regular file", quantity, value=str(path))
    with open(path, "rb") as f:
        data = f.read(MAX_FILE_BYTES + 1)
    if len(data) > MAX_FILE_BYTES:
        raise invalid(
            f"{path}: larger than the {MAX_FILE_BYTES // (1024 * 1024)} MiB a file may be", quantity, value=str(path)
        )
    return data


def read_text(path, quantity: str) -> str:
    """The file `path` as UTF-8 text (see `read_bytes`)."""
    data = read_bytes(path, quantity)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as err:
        raise invalid(
            f"{path}: not UTF-8 text (byte {err.start} is {data[err.start : err.start + 1]!r})",
            quantity,
            value=str(path),
        ) from None


def parse_json(text: str, where: str, quantity: str) -> Any:
    """JSON `text` (from `where`, a file name or "JSON text"), NaN and infinities allowed
    (`Result.to_json` writes them)."""
    return _parse(json.loads, "JSON", text, where, quantity)


def parse_toml(text: str, where: str, quantity: str) -> Any:
    if sys.version_info >= (3, 11):
        import tomllib
    else:  # pragma: no cover - Python < 3.11
        import tomli as tomllib
    return _parse(tomllib.loads, "TOML", text, where, quantity)


def _parse(parser: Callable[[str], Any], language: str, text: str, where: str, quantity: str) -> Any:
    """`parser(text)`, its errors (JSONDecodeError and TOMLDecodeError are ValueErrors) and a
    nesting deep enough to exhaust the stack as one-line `InvalidArgumentError`s."""
    try:
        return parser(text)
    except ValueError as err:
        raise invalid(f"{where}: not valid {language}: {one_line(str(err))}", quantity) from None
    except RecursionError:
        raise invalid(f"{where}: nested too deeply to be an hstraj file", quantity) from None
