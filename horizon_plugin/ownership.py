"""Output folders a command owns: a lock while it writes, a manifest of the files it made.

``horizon study --out DIR`` (and ``sweep``) hold ``DIR/.horizon-<tool>.lock`` (an advisory
``flock``, released by the kernel when the process dies, even by SIGKILL) so that a second run on
the same folder is refused with one line, and keep ``DIR/.horizon-<tool>.json``: the files the
last run made (``files``), the files that were there before it started (``foreign``) and its
``state`` (``running``, ``complete``, ``interrupted``, ``failed``). A re-run removes only the
files the manifest lists; a file it did not make is never removed. A folder that is not empty and
holds no manifest is refused unless ``force``, and so is one holding a foreign file the run could
overwrite (a name of the kind it writes).
"""

from __future__ import annotations

import contextlib
import fnmatch
import os
from pathlib import Path
from typing import IO, Any

import orjson

from .errors import UserInputError

__all__ = [
    "OwnedDir",
]


def _files(root: Path) -> set[str]:
    """Every file (and symlink) under ``root``, as POSIX paths relative to it."""
    out: set[str] = set()
    for dirpath, dirnames, filenames in os.walk(root):
        rel = Path(dirpath).relative_to(root)
        for name in filenames + [d for d in dirnames if (Path(dirpath) / d).is_symlink()]:
            out.add((rel / name).as_posix())
    return out


class OwnedDir:
    """A folder written by one run at a time, whose own files are listed in a manifest.

    Parameters
    ----------
    out
        The folder (created if missing).
    tool
        The command's name (``study``, ``sweep``), in the lock's and manifest's names.
    patterns
        Glob patterns (relative to ``out``) of the files the command writes; a foreign file
        matching one is refused unless ``force``.
    force
        Write into a folder that is not the command's own (foreign files are still never removed;
        one of the same name as an output may be overwritten).
    """

    def __init__(self, out: str | Path, tool: str, patterns: tuple[str, ...], force: bool = False) -> None:
        self.out = Path(out)
        self.tool = tool
        self.patterns = patterns
        self.force = force
        self.manifest_path = self.out / f".horizon-{tool}.json"
        self.lock_path = self.out / f".horizon-{tool}.lock"
        self._lock: IO[bytes] | None = None
        self.owned: set[str] = set()
        self.foreign: set[str] = set()
        self.previous: dict[str, Any] = {}

    # -- the lock ----------------------------------------------------------------------------
    def acquire(self) -> OwnedDir:
        """Create the folder, take the lock, read the manifest and check the folder is ours."""
        import fcntl

        if self.out.exists() and not self.out.is_dir():
            raise UserInputError(f"--out {self.out}: exists and is not a directory")
        try:
            self.out.mkdir(parents=True, exist_ok=True)
            fh = open(self.lock_path, "ab")  # noqa: SIM115 - held for the run's lifetime
        except OSError as exc:
            raise UserInputError(f"--out {self.out}: cannot write here: {exc.strerror or exc}") from None
        try:
            fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            fh.close()
            raise UserInputError(
                f"--out {self.out}: another horizon {self.tool} is writing it (lock {self.lock_path.name} "
                "held); wait for it to finish or choose another folder"
            ) from None
        self._lock = fh
        try:
            self._check()
        except BaseException:
            self.release()
            raise
        return self

    def release(self) -> None:
        """Drop the lock (the lock file stays: removing it could race with a waiting run)."""
        if self._lock is not None:
            with contextlib.suppress(OSError):
                self._lock.close()
            self._lock = None

    def __enter__(self) -> OwnedDir:
        return self.acquire()

    def __exit__(self, *exc: Any) -> None:
        self.release()

    # -- the manifest --------------------------------------------------------------------------
    def _own_names(self) -> set[str]:
        return {self.manifest_path.name, self.lock_path.name, self.manifest_path.name + ".tmp"}

    def _check(self) -> None:
        present = _files(self.out) - self._own_names()
        if self.manifest_path.is_file():
            try:
                m = orjson.loads(self.manifest_path.read_bytes())
                listed = {str(f) for f in m.get("files", [])}
                before = {str(f) for f in m.get("foreign", [])}
                state = str(m.get("state", ""))
            except (orjson.JSONDecodeError, AttributeError, TypeError):
                raise UserInputError(
                    f"--out {self.out}: {self.manifest_path.name} is damaged; cannot tell which files are "
                    f"horizon {self.tool}'s (remove it to start over, keeping the files)"
                ) from None
            self.previous = m
            owned = {f for f in listed if self._inside(f)}
            if state == "running":
                # a run killed before it could list its files: what appeared since it started is its
                owned |= {f for f in present - before if self._inside(f)}
            self.owned = owned & present
        elif present and not self.force:
            example = sorted(present)[0]
            raise UserInputError(
                f"--out {self.out}: not empty ({len(present)} files, e.g. {example}) and not made by "
                f"horizon {self.tool} (no {self.manifest_path.name}); choose a new folder, or pass "
                "--force to write into it (nothing there is removed)"
            )
        self.foreign = present - self.owned
        risky = sorted(f for f in self.foreign if any(fnmatch.fnmatch(f, p) for p in self.patterns))
        if risky and not self.force:
            raise UserInputError(
                f"--out {self.out}: {risky[0]} was not made by horizon {self.tool} and an output of the "
                "same kind could overwrite it; move it, or pass --force"
            )

    def _inside(self, rel: str) -> bool:
        p = Path(rel)
        return not p.is_absolute() and ".." not in p.parts and rel not in self._own_names()

    def remove_owned(self) -> list[str]:
        """Remove the files the last run made (and only those); returns their names."""
        removed = []
        for rel in sorted(self.owned):
            f = self.out / rel
            if f.is_symlink() or f.is_file():
                with contextlib.suppress(FileNotFoundError):
                    f.unlink()
                removed.append(rel)
        self.owned = set()
        self.write("running")
        return removed

    def write(self, state: str) -> None:
        """Claim every file that appeared since the start and rewrite the manifest (atomically)."""
        now = _files(self.out) - self._own_names()
        self.owned = {f for f in now - self.foreign if self._inside(f)} | (self.owned & now)
        from . import __version__

        blob = orjson.dumps(
            {
                "tool": f"horizon {self.tool}",
                "version": __version__,
                "state": state,
                "pid": os.getpid(),
                "files": sorted(self.owned),
                "foreign": sorted(self.foreign),
            },
            option=orjson.OPT_INDENT_2,
        )
        tmp = self.manifest_path.with_name(self.manifest_path.name + ".tmp")
        tmp.write_bytes(blob)
        os.replace(tmp, self.manifest_path)
