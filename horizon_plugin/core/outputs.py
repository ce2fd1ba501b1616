"""Where a command writes: new outputs (or replaced with ``--force``), of the right kind, writable.

An output is new (or replaced only with ``--force``), of the right kind (a folder, a file, a log),
and in a folder this process can write in; one line otherwise.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
import unicodedata
from collections.abc import Iterator, Sequence
from pathlib import Path

from .errors import UserInputError

__all__ = [
    "check_sweep_out",
    "check_writable",
    "file_out",
    "log_out",
    "out_dir",
    "printable",
    "refuse_existing",
    "written_whole",
]


#: The character classes never printed raw: controls (escape sequences, carriage returns), format
#: characters (bidirectional overrides), line and paragraph separators, surrogates.
_UNPRINTABLE = frozenset({"Cc", "Cf", "Zl", "Zp", "Cs"})


def printable(text: object) -> str:
    """Text from a file made safe for a terminal: each control or format character escaped.

    Parameters
    ----------
    text
        A string (anything else is made one with ``str``) read from a log, a folder, a page.

    Returns
    -------
    str
        The text, ``\\x1b`` for ESC, ``\\n`` for a newline, ``\\u202e`` for a bidirectional override.
    """
    s = str(text)
    if s.isprintable():
        return s
    out = []
    for ch in s:
        if unicodedata.category(ch) in _UNPRINTABLE:
            n = ord(ch)
            out.append(
                {"\n": "\\n", "\r": "\\r", "\t": "\\t"}.get(ch)
                or (f"\\x{n:02x}" if n < 0x100 else f"\\u{n:04x}")
            )
        else:
            out.append(ch)
    return "".join(out)


def out_dir(path: str) -> Path:
    """A folder output (``--out DIR``), created if missing, writable."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise UserInputError(f"--out {path}: exists and is not a directory")
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UserInputError(f"--out {path}: cannot create the folder: {exc.strerror or exc}") from None
    check_writable(p, f"--out {path}")
    return p


def check_writable(folder: Path, what: str) -> None:
    """Refuse a folder this process cannot create files in (read-only, not ours).

    Parameters
    ----------
    folder
        The folder.
    what
        How the user named it, for the message (e.g. ``--out DIR``).
    """
    try:
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as exc:
        raise UserInputError(f"{what}: cannot write in {folder}: {exc.strerror or exc}") from None


def refuse_existing(paths: Sequence[Path], force: bool, what: str = "--out") -> None:
    """An existing finished output is never replaced without --force.

    Parameters
    ----------
    paths
        The outputs the command would write.
    force
        ``--force`` was given: replacing is allowed.
    what
        The option that named them, for the message.
    """
    if force:
        return
    for f in paths:
        if f.exists() or f.is_symlink():
            raise UserInputError(f"{what} {f}: exists; pass --force to replace it")


def log_out(path: str, force: bool = False) -> Path:
    """A log output (``--out LOG``): a file path in an existing, writable folder, new unless ``force``.

    Parameters
    ----------
    path
        The path the user gave.
    force
        Replace an existing file.

    Returns
    -------
    Path
        The path.
    """
    return file_out(path, force, f"e.g. {path}/run.mcap", kind="a log file path")


def file_out(path: str, force: bool, example: str, kind: str = "a file") -> Path:
    """A file output: its folder exists and is writable, it is not a folder, it is new unless --force.

    Parameters
    ----------
    path
        The path the user gave.
    force
        Replace an existing file.
    example
        What a right answer looks like, for the message.
    kind
        What the option expects, for the message.

    Returns
    -------
    Path
        The path.
    """
    p = Path(path)
    if p.is_dir():
        raise UserInputError(f"--out {path}: is a directory, expected {kind} ({example})")
    if not p.parent.exists():
        raise UserInputError(f"--out {path}: folder {p.parent} does not exist")
    if p.exists() and not p.is_file():
        expected = f", expected {kind}" if kind != "a file" else ""
        raise UserInputError(f"--out {path}: exists and is not a regular file{expected}")
    refuse_existing([p], force)
    check_writable(p.parent, f"--out {path}")
    return p


def check_sweep_out(path: str) -> None:
    """A sweep's ``--out``: a folder (or a path to one) in a writable place."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise UserInputError(f"--out {path}: exists and is not a directory")
    parent = p if p.exists() else next((a for a in p.absolute().parents if a.exists()), Path("/"))
    check_writable(parent, f"--out {path}")


@contextlib.contextmanager
def written_whole(path: Path) -> Iterator[Path]:
    """Write a file whole or not at all: the block writes the temporary path this yields.

    The temporary file is hidden beside ``path`` with the same suffix (writers that choose the
    format by the suffix still do); it replaces ``path`` when the block ends normally, and is
    removed when it raises (an error, Ctrl-C), so no partial output is ever left.

    Parameters
    ----------
    path
        The output file.

    Yields
    ------
    Path
        Where the block writes.
    """
    tmp = path.with_name(f".{path.stem}.{os.getpid()}.partial{path.suffix}")
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()
