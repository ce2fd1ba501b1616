"""Output folders a command owns: a lock while it writes, a manifest of the files it wrote.

``horizon study --out DIR`` (and ``sweep``) hold ``DIR/.horizon-<tool>.lock`` (an advisory
``flock``, released by the kernel when the process dies, even by SIGKILL) so that a second run on
the same folder is refused with one line, and keep ``DIR/.horizon-<tool>.json``: its ``state``
(``running``, ``complete``, ``interrupted``, ``failed``), the files the runs wrote (``files``, and
``written``: each one's size and sha256) and the other files there (``foreign``).

A file is the command's only by what it wrote: each writer records the file it has just written
(:func:`record_written`, from any process) in ``DIR/.horizon-<tool>.journal``, folded into the
manifest when it is rewritten, so even a run killed by SIGKILL leaves the record of what it wrote.
A re-run removes only the recorded files whose size and hash still match; a changed or unknown
file is kept and reported. A folder that is not empty and holds no manifest is refused unless
``force``, and so is one holding a kept file the run could overwrite (a name of the kind it writes).

Nothing is written or read through a symbolic link: a folder the command writes into (``logs/``),
a file of the kinds it writes, or its own lock, manifest or journal that is a link is refused with
one line, even with ``force``; :func:`inside` refuses a path that leaves the folder.
"""

from __future__ import annotations

import contextlib
import fnmatch
import hashlib
import os
from collections.abc import Iterable
from pathlib import Path
from typing import IO, Any

import orjson

from .errors import UserInputError
from .outputs import printable

__all__ = [
    "OwnedDir",
    "digest",
    "inside",
    "record_written",
]


def _files(root: Path) -> set[str]:
    """Every file (and symlink) under ``root``, as POSIX paths relative to it."""
    out: set[str] = set()
    for dirpath, dirnames, filenames in os.walk(root):
        rel = Path(dirpath).relative_to(root)
        for name in filenames + [d for d in dirnames if (Path(dirpath) / d).is_symlink()]:
            out.add((rel / name).as_posix())
    return out


def inside(folder: Path, rel: str, what: str = "") -> Path:
    """``folder / rel``, refused (one line) if it leaves ``folder`` or passes through a link.

    Parameters
    ----------
    folder
        The folder (itself may be a link: the user named it).
    rel
        A path relative to it, as a file of the folder names it.
    what
        How the file came to be named, for the message (e.g. ``study.json's summary``).

    Returns
    -------
    Path
        The path (which may not exist).
    """
    p = Path(rel)
    named = f" (named by {what})" if what else ""
    if not rel or p.is_absolute() or ".." in p.parts or "\0" in rel:
        raise UserInputError(f"{folder}: '{printable(rel)}'{named} is not a path inside the folder; refused")
    at = folder
    for part in p.parts:
        at = at / part
        if at.is_symlink():
            raise UserInputError(
                f"{folder}: {printable(at.relative_to(folder).as_posix())}{named} is a symbolic link; "
                "nothing is read or written through one (replace it by the file or folder itself)"
            )
    if not (folder.resolve() / rel).resolve().is_relative_to(folder.resolve()):
        raise UserInputError(f"{folder}: {printable(rel)}{named} resolves outside the folder; refused")
    return folder / p


def digest(path: Path) -> tuple[int, str]:
    """A regular file's size in bytes and sha256 (hex), read without following a link.

    Parameters
    ----------
    path
        The file.

    Returns
    -------
    (int, str)
        Its size and hash.
    """
    fd = os.open(path, os.O_RDONLY | os.O_NOFOLLOW)
    h = hashlib.sha256()
    size = 0
    with os.fdopen(fd, "rb") as fh:
        while chunk := fh.read(1 << 20):
            h.update(chunk)
            size += len(chunk)
    return size, h.hexdigest()


def _journal_path(folder: Path, tool: str) -> Path:
    return folder / f".horizon-{tool}.journal"


def record_written(folder: Path, tool: str, paths: Iterable[str | Path]) -> None:
    """Record files a run has just written in the folder's journal, each with its size and sha256.

    Safe from several processes at once (each line is appended under a lock). A path outside the
    folder, through a link, or not a regular file is not recorded.

    Parameters
    ----------
    folder
        The command's folder.
    tool
        The command's name (``study``).
    paths
        The files written (absolute, or relative to the working directory).
    """
    folder = Path(folder)
    lines = []
    for p in paths:
        rel = Path(os.path.relpath(os.path.abspath(p), os.path.abspath(folder))).as_posix()
        try:
            f = inside(folder, rel)
            if not f.is_file():
                continue
            size, sha = digest(f)
        except (UserInputError, OSError):
            continue
        lines.append(orjson.dumps({"file": rel, "size_bytes": size, "sha256": sha}) + b"\n")
    if not lines:
        return
    import fcntl

    flags = os.O_WRONLY | os.O_APPEND | os.O_CREAT | os.O_NOFOLLOW
    fd = os.open(_journal_path(folder, tool), flags, 0o644)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        os.write(fd, b"".join(lines))
    finally:
        os.close(fd)


def _entry(value: Any) -> dict[str, Any] | None:
    """A recorded file's size and hash, or ``None`` if the record is not one."""
    if not isinstance(value, dict):
        return None
    size, sha = value.get("size_bytes"), value.get("sha256")
    if type(size) is not int or not isinstance(sha, str) or len(sha) != 64:
        return None
    return {"size_bytes": size, "sha256": sha}


class OwnedDir:
    """A folder written by one run at a time, whose own files are recorded in a manifest.

    Parameters
    ----------
    out
        The folder (created if missing).
    tool
        The command's name (``study``, ``sweep``), in the lock's and manifest's names.
    patterns
        Glob patterns (relative to ``out``) of the files the command writes; a file matching one
        that is not the command's (unknown, or changed since it was written) is refused unless
        ``force``. The first part of a pattern in a subfolder (``logs`` of ``logs/*.mcap``) is a
        folder the command writes into.
    force
        Write into a folder that is not the command's own (other files are still never removed;
        one of the same name as an output may be overwritten).
    writes
        The patterns of the files this run writes, if only some of ``patterns`` (``horizon report``
        writes the pages alone): only a kept file matching one of these is refused; a link matching
        any of ``patterns`` still is.
    """

    def __init__(
        self,
        out: str | Path,
        tool: str,
        patterns: tuple[str, ...],
        force: bool = False,
        writes: tuple[str, ...] | None = None,
    ) -> None:
        self.out = Path(out)
        self.tool = tool
        self.patterns = patterns
        self.writes = patterns if writes is None else writes
        self.force = force
        self.manifest_path = self.out / f".horizon-{tool}.json"
        self.lock_path = self.out / f".horizon-{tool}.lock"
        self.journal_path = _journal_path(self.out, tool)
        self._lock: int | IO[bytes] | None = None
        #: the command's files: each one's recorded size and sha256, by name
        self.owned: dict[str, dict[str, Any]] = {}
        self.foreign: set[str] = set()
        #: recorded files that changed since, and files new since the last run: kept, to report
        self.kept: list[str] = []
        self.previous: dict[str, Any] = {}
        self._journal_from = 0

    # -- the lock ----------------------------------------------------------------------------
    def acquire(self) -> OwnedDir:
        """Create the folder, take the lock, read the manifest and check the folder is ours."""
        import fcntl

        if self.out.exists() and not self.out.is_dir():
            raise UserInputError(f"--out {self.out}: exists and is not a directory")
        try:
            self.out.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise UserInputError(f"--out {self.out}: cannot write here: {exc.strerror or exc}") from None
        for own in (self.lock_path, self.manifest_path, self.journal_path):
            if own.is_symlink():
                raise UserInputError(
                    f"--out {self.out}: {own.name} is a symbolic link; horizon {self.tool} reads and writes "
                    "nothing through one (remove the link)"
                )
        try:
            fd = os.open(self.lock_path, os.O_WRONLY | os.O_APPEND | os.O_CREAT | os.O_NOFOLLOW, 0o644)
        except OSError as exc:
            raise UserInputError(f"--out {self.out}: cannot write here: {exc.strerror or exc}") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            os.close(fd)
            raise UserInputError(
                f"--out {self.out}: another horizon {self.tool} is writing it (lock {self.lock_path.name} "
                "held); wait for it to finish or choose another folder"
            ) from None
        self._lock = fd
        try:
            self._check()
        except BaseException:
            self.release()
            raise
        return self

    def release(self) -> None:
        """Drop the lock (the lock file stays: removing it could race with a waiting run)."""
        if isinstance(self._lock, int):
            with contextlib.suppress(OSError):
                os.close(self._lock)
        self._lock = None

    def __enter__(self) -> OwnedDir:
        return self.acquire()

    def __exit__(self, *exc: Any) -> None:
        self.release()

    # -- the manifest --------------------------------------------------------------------------
    def _own_names(self) -> set[str]:
        return {
            self.manifest_path.name,
            self.lock_path.name,
            self.manifest_path.name + ".tmp",
            self.journal_path.name,
        }

    def _kind(self, rel: str) -> bool:
        return any(fnmatch.fnmatch(rel, p) for p in self.patterns)

    def _refuse_links(self, present: set[str]) -> None:
        """No folder the command writes into, and no file of its kinds, may be a link."""
        for sub in sorted({p.split("/")[0] for p in self.patterns if "/" in p}):
            d = self.out / sub
            if d.is_symlink() or (d.exists() and not d.is_dir()):
                what = "a symbolic link" if d.is_symlink() else "not a folder"
                raise UserInputError(
                    f"--out {self.out}: {sub} is {what}; horizon {self.tool} writes its {sub} there and "
                    "reads and writes nothing through a link (replace it by a folder)"
                )
        links = sorted(f for f in present if (self.out / f).is_symlink() and self._kind(f))
        if links:
            raise UserInputError(
                f"--out {self.out}: {printable(links[0])} is a symbolic link where horizon {self.tool} "
                "writes a file of that name; nothing is written through a link (remove it)"
            )

    def _journal(self) -> dict[str, dict[str, Any]]:
        """The journal's records from where this run began reading it (a torn last line is skipped)."""
        try:
            fd = os.open(self.journal_path, os.O_RDONLY | os.O_NOFOLLOW)
        except FileNotFoundError:
            return {}
        with os.fdopen(fd, "rb") as fh:
            fh.seek(self._journal_from)
            blob = fh.read()
        out: dict[str, dict[str, Any]] = {}
        for line in blob.splitlines():
            try:
                rec = orjson.loads(line)
            except orjson.JSONDecodeError:
                continue
            e = _entry(rec)
            if e is not None and isinstance(rec.get("file"), str):
                out[rec["file"]] = e
        return out

    def _check(self) -> None:
        present = _files(self.out) - self._own_names()
        self._refuse_links(present)
        recorded: dict[str, dict[str, Any]] = {}
        if self.manifest_path.is_file():
            try:
                m = orjson.loads(self.manifest_path.read_bytes())
                before = {str(f) for f in m.get("foreign", [])}
                written = m.get("written", {})
                recorded = {str(k): e for k, v in written.items() if (e := _entry(v)) is not None}
            except (orjson.JSONDecodeError, AttributeError, TypeError):
                raise UserInputError(
                    f"--out {self.out}: {self.manifest_path.name} is damaged; cannot tell which files are "
                    f"horizon {self.tool}'s (remove it to start over, keeping the files)"
                ) from None
            self.previous = m
        elif present and not self.force:
            example = sorted(present)[0]
            raise UserInputError(
                f"--out {self.out}: not empty ({len(present)} files, e.g. {printable(example)}) and not made "
                f"by horizon {self.tool} (no {self.manifest_path.name}); choose a new folder, or pass "
                "--force to write into it (nothing there is removed)"
            )
        else:
            before = set()
        recorded.update(self._journal())  # what a run wrote after the manifest (one killed, say)
        with contextlib.suppress(FileNotFoundError):
            self._journal_from = self.journal_path.stat().st_size
        changed = set()
        for rel in sorted(present & set(recorded)):
            if self._matches(rel, recorded[rel]):
                self.owned[rel] = recorded[rel]
            else:
                changed.add(rel)
        self.foreign = present - set(self.owned)
        self.kept = sorted(f for f in self.foreign if f in changed or f not in before)
        risky = sorted(f for f in self.foreign if any(fnmatch.fnmatch(f, p) for p in self.writes))
        if risky and not self.force:
            f = risky[0]
            if f in changed:
                why = f"changed since horizon {self.tool} wrote it"
            elif f.endswith(".partial"):
                why = (
                    f"not recorded as written by horizon {self.tool} "
                    "(an unfinished log of a run that was killed?)"
                )
            elif self.previous and "written" not in self.previous:
                why = f"not recorded as written by horizon {self.tool} (its manifest records no file's hash)"
            else:
                why = f"not recorded as written by horizon {self.tool}"
            raise UserInputError(
                f"--out {self.out}: {printable(f)} is {why} and an output of the same kind could overwrite "
                "it; move it, or pass --force (it is kept)"
            )

    def _matches(self, rel: str, entry: dict[str, Any]) -> bool:
        """The file is still the one recorded (a regular file inside, same size and sha256)."""
        try:
            f = inside(self.out, rel)
            if not f.is_file() or f.stat().st_size != entry["size_bytes"]:
                return False
            return digest(f) == (entry["size_bytes"], entry["sha256"])
        except (UserInputError, OSError):
            return False

    def remove_owned(self) -> list[str]:
        """Remove the files the runs wrote that are still as written (and only those).

        Returns
        -------
        list of str
            The names removed.
        """
        removed = []
        for rel, entry in sorted(self.owned.items()):
            if self._matches(rel, entry):
                with contextlib.suppress(FileNotFoundError):
                    (self.out / rel).unlink()
                removed.append(rel)
        self.owned = {}
        self.write("running")
        return removed

    def record(self, paths: Iterable[str | Path]) -> None:
        """Record files this run has just written (:func:`record_written`).

        Parameters
        ----------
        paths
            The files.
        """
        record_written(self.out, self.tool, paths)

    def write(self, state: str) -> None:
        """Fold the journal into the manifest and rewrite it (atomically), then remove the journal.

        Called when no other process of the run is writing (before the workers start, after they end).

        Parameters
        ----------
        state
            ``running``, ``complete``, ``interrupted`` or ``failed``.
        """
        import fcntl

        fd = os.open(self.journal_path, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX)  # no record lost between reading and emptying it
            written = {**self.owned, **self._journal()}
            self._write_manifest(state, written)
            os.unlink(self.journal_path)  # its records are in the manifest now (no writer is running)
            self._journal_from = 0
        finally:
            os.close(fd)

    def _write_manifest(self, state: str, written: dict[str, dict[str, Any]]) -> None:
        now = _files(self.out) - self._own_names()
        self.owned = {
            f: e for f, e in sorted(written.items()) if f in now and not (self.out / f).is_symlink()
        }
        from horizon_plugin import __version__

        blob = orjson.dumps(
            {
                "tool": f"horizon {self.tool}",
                "version": __version__,
                "state": state,
                "pid": os.getpid(),
                "files": sorted(self.owned),
                "foreign": sorted(now - set(self.owned)),
                "written": self.owned,
            },
            option=orjson.OPT_INDENT_2,
        )
        tmp = self.manifest_path.with_name(self.manifest_path.name + ".tmp")
        if tmp.is_symlink():
            tmp.unlink()
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_TRUNC | os.O_NOFOLLOW, 0o644)
        with os.fdopen(fd, "wb") as fh:
            fh.write(blob)
        os.replace(tmp, self.manifest_path)
