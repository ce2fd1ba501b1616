"""The gyro horizon as an FMI 2.0 co-simulation FMU, built with pythonfmu: ``horizon export-fmu``.

The FMU holds pythonfmu's prebuilt FMI library (``binaries/linux64/gyro_horizon.so``, no compiler
needed), pythonfmu's Python files, a one-line entry module that imports
:class:`horizon_plugin.export.fmu_slave.GyroHorizonSlave`, and the instrument's parameters
(``resources/horizon_params.json``: the parameters' start values). It runs this package's
instrument, so it needs, where it runs, a CPython >= 3.11 in which ``horizon_plugin`` is
installed (pythonfmu itself need not be: the FMU carries it). The library calls the Python C API
of the process that loads it: a Python master (fmpy) provides it; a master that is not a Python
program must load that Python's ``libpython3.x.so`` first (README, "The horizon as an FMU").

The FMU's interface (its variables, their units, the parameters' file) is
:mod:`horizon_plugin.export.fmu_interface`.
"""

from __future__ import annotations

import os
import sys
import tempfile
import zipfile
from dataclasses import dataclass
from pathlib import Path

from horizon_plugin.core.errors import HorizonError, UserInputError
from horizon_plugin.core.outputs import file_out
from horizon_plugin.instrument.params import HorizonParams

from .fmu_interface import PARAMS_FILE, params_to_json

__all__ = [
    "ENTRY_MODULE",
    "PLATFORMS",
    "FmuExport",
    "check_fmu_out",
    "export_fmu",
]

#: The module the FMU imports first (``resources/slavemodule.txt`` names it).
ENTRY_MODULE = "gyro_horizon_fmu"
_ENTRY_SOURCE = '''"""Entry module of a gyro-horizon FMU exported by horizon_plugin (horizon export-fmu).

The slave is horizon_plugin's own class: this FMU runs the installed package's instrument.
"""

# pythonfmu 0.7.0's loader runs this file again in this module's namespace at every instantiation
# and then releases a reference to that namespace it never took (findClass: Py_DECREF of the
# borrowed PyModule_GetDict), which frees it by the second instance in one process (a bug
# reported upstream, on pythonfmu's tracker). Each run of this line takes the reference that
# release gives back.
globals().setdefault("_NAMESPACE_REFS", []).append(globals())

try:
    from horizon_plugin.export.fmu_slave import GyroHorizonSlave
except ImportError as exc:
    raise ImportError(
        "this FMU runs horizon_plugin's gyro horizon: install horizon_plugin in the Python that "
        f"runs the FMU ({exc})"
    ) from exc

__all__ = ["GyroHorizonSlave"]
'''
#: Binaries of pythonfmu's that the FMU keeps: the platforms this project runs on.
PLATFORMS = ("linux64",)


@dataclass(frozen=True)
class FmuExport:
    """An exported FMU.

    Parameters
    ----------
    path
        The file written.
    size_bytes
        Its size.
    params
        The instrument's parameters (the parameters' start values).
    files
        The archive's members.
    """

    path: Path
    size_bytes: int
    params: HorizonParams
    files: tuple[str, ...]


def check_fmu_out(path: str, force: bool) -> Path:
    """``--out`` of ``export-fmu``: a new ``.fmu`` file (replaced only with ``force``) in a writable folder.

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
    out = file_out(path, force, "e.g. gyro_horizon.fmu")
    if out.suffix != ".fmu":
        raise UserInputError(f"--out {path}: expected a file name ending in .fmu (e.g. gyro_horizon.fmu)")
    return out


def export_fmu(path: str | Path, params: HorizonParams | None = None) -> FmuExport:
    """Build the FMU with pythonfmu and write it to ``path`` whole (a temporary file renamed).

    Parameters
    ----------
    path
        The ``.fmu`` file to write (replaced if it exists: check it first with
        :func:`check_fmu_out`).
    params
        The instrument's parameters, the FMU parameters' start values (the paper's instrument if
        omitted).

    Returns
    -------
    FmuExport
        What was written.

    Raises
    ------
    HorizonError
        pythonfmu is not installed.
    """
    try:
        from pythonfmu import FmuBuilder
    except ImportError:
        raise HorizonError(
            "pythonfmu is not installed: pip install 'horizon_plugin[fmu]' (pythonfmu builds the FMU)"
        ) from None
    params = params if params is not None else HorizonParams()
    out = Path(path)
    with tempfile.TemporaryDirectory(prefix=".horizon-export-fmu-", dir=out.parent) as tmp:
        work = Path(tmp)
        src = work / "src"
        src.mkdir()
        script = src / f"{ENTRY_MODULE}.py"
        script.write_text(_ENTRY_SOURCE)
        (src / PARAMS_FILE).write_text(params_to_json(params))
        saved_path = list(sys.path)
        try:  # pythonfmu imports the entry module from its folder, and leaves that on sys.path
            built = FmuBuilder.build_FMU(script, dest=work / "built.fmu", project_files=[src / PARAMS_FILE])
        finally:
            sys.path[:] = saved_path
            sys.modules.pop(ENTRY_MODULE, None)
        part = work / out.name
        files = _repack(Path(built), part)
        os.replace(part, out)
    return FmuExport(out, out.stat().st_size, params, files)


def _repack(src: Path, dst: Path) -> tuple[str, ...]:
    """pythonfmu's archive, deflated, with the binaries of :data:`PLATFORMS` only."""
    kept = []
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w", zipfile.ZIP_DEFLATED) as zout:
        for info in zin.infolist():
            parts = info.filename.split("/")
            if parts[0] == "binaries" and len(parts) > 1 and parts[1] not in PLATFORMS:
                continue
            zout.writestr(info.filename, zin.read(info), zipfile.ZIP_DEFLATED)
            kept.append(info.filename)
    return tuple(kept)
