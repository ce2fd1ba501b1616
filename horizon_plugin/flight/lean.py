"""The co-simulation's lean loop: JSBSim's state read through pre-bound getters, the compiled
instrument step, the indication published through pre-bound setters, and each step's row written
into a preallocated block that the sinks take a simulated second at a time.

It flies the Python instrument on the compiled step (:class:`~horizon_plugin.instrument.compiled.CompiledGyroHorizon`)
without an option that transforms the step's inputs, the co-simulation's common case. It does per
step what :meth:`Cosim.samples <horizon_plugin.flight.cosim.Cosim.samples>`, the instrument step,
:class:`~horizon_plugin.flight.tree.PropertyTreeSink` and the sinks do in the general loop
(:func:`horizon_plugin.loop.runner.drive`), in the same order and with the same arithmetic, so the two
loops log the same numbers bit for bit (``tests/test_lean_loop.py``); only no
:class:`~horizon_plugin.core.samples.FdmSample` or :class:`~horizon_plugin.instrument.gyro.HorizonOutput`
is built. Interrupts and the progress callback are honoured between blocks (a simulated second,
about 10 ms of wall time), so every sink still holds whole steps. The log writer closes its chunks
where it always did (after the first step of each simulated second), each once the block holding
that step is handed over: a run killed outright (SIGKILL, power) loses up to about two simulated
seconds, against one in the general loop; an interrupt loses nothing.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any, Protocol

import numpy as np

from horizon_plugin.core.interrupts import check as check_interrupt
from horizon_plugin.instrument.compiled import CompiledGyroHorizon
from horizon_plugin.instrument.gyro import bad_input_message
from horizon_plugin.instrument.rows import ROW_SIZE
from horizon_plugin.loop.row_step import cosim_row, cosim_row_lite, set_scale

from .tree import StateNodes

__all__ = ["BlockSink", "lean_drive"]


class BlockSink(Protocol):
    """A sink that takes a block of consecutive steps' rows (:data:`~horizon_plugin.instrument.rows.ROW_COLUMNS`)."""

    def write_block(self, first_step: int, rows: np.ndarray) -> None:
        """Take the rows of steps ``first_step``, ``first_step + 1``, ... (copy what is kept).

        Parameters
        ----------
        first_step
            The index of the block's first step.
        rows
            ``(n, ROW_SIZE)`` rows; the buffer is reused after the call.
        """


def lean_drive(
    cosim: Any,
    nodes: StateNodes,
    instrument: CompiledGyroHorizon,
    sinks: Sequence[BlockSink],
    progress: Callable[[float], None] | None = None,
    full: bool = True,
) -> int:
    """Fly ``cosim``'s steps with the compiled instrument coupled, each block of rows to the sinks.

    Parameters
    ----------
    cosim
        The loaded :class:`~horizon_plugin.flight.cosim.Cosim` (its FDM, step count and errors).
    nodes
        The FDM's state and output nodes.
    instrument
        The compiled instrument, stepped in place.
    sinks
        Each gets ``write_block(first_step, rows)``; a failure mid-block still hands them the
        whole steps before it.
    progress
        Called with the simulated time after every block.
    full
        Read and record everything (:func:`~horizon_plugin.loop.row_step.cosim_row`: for a log or a
        kept flight); ``False`` reads only the instrument's inputs and the height
        (:func:`~horizon_plugin.loop.row_step.cosim_row_lite`: the other columns are NaN).

    Returns
    -------
    int
        The number of steps run.

    Raises
    ------
    RunFailedError
        JSBSim failed, the state is not finite, or the aircraft hit the ground.
    ValueError
        The instrument refused a step's inputs (the step and its time named).
    """
    fdm = cosim.fdm
    dt = float(fdm.get_delta_t())
    where = cosim.scenario.path
    per_block = max(1, int(round(1.0 / dt)))
    block = np.zeros((per_block, ROW_SIZE))
    ws = instrument.workspace
    terrain_m = cosim.ground_floor_m(nodes)
    factors, ground_m = nodes.scale(terrain_m)
    set_scale(ws, factors, ground_m, dt, per_block)
    g0, g1, g2, g3, g4, g5, g6, g7, g8, g9, g10, g11, g12, g13, g14, g15, g16, g17, g18, g19 = nodes.raw
    l0, l1, l2, l3, l4, l5, l6, l7 = nodes.lite
    vac = nodes.suction
    s0, s1, s2, s3, s4, s5, s6, s7, s8, s9, s10, s11, s12 = (n.set_double_value for n in nodes.out)
    writers = tuple(s.write_block for s in sinks)
    run, row, row_lite = fdm.run, cosim_row, cosim_row_lite
    nan = math.nan
    k0 = i = 0
    alive = True
    try:
        for k in range(cosim.n_steps()):
            if k:
                try:
                    alive = run()
                except Exception as exc:  # JSBSim raises plain RuntimeError types
                    raise cosim.jsbsim_error(exc, f"JSBSim failed at t = {k * dt:.3f} s") from None
            if full:
                r = row(
                    ws, block, k, g0(), g1(), g2(), g3(), g4(), g5(), g6(), g7(), g8(), g9(), g10(), g11(),
                    g12(), g13(), g14(), g15(), g16(), g17(), g18(), g19(), nan if vac is None else vac(),
                )  # fmt: skip
            else:
                r = row_lite(ws, block, k, l0(), l1(), l2(), l3(), l4(), l5(), l6(), l7())
            if r[0] != 0.0:
                _unusual(r[0], k, dt, block[i], nodes, terrain_m, where)
            s0(r[1])
            s1(r[2])
            s2(r[3])
            s3(r[4])
            s4(r[5])
            s5(r[6])
            s6(r[7])
            s7(r[8])
            s8(r[9])
            s9(r[10])
            s10(r[11])
            s11(r[12])
            s12(r[13])
            i += 1
            if i == per_block:
                first, k0, i = k0, k0 + i, 0  # before the writers: a writer's failure is not retried below
                for w in writers:
                    w(first, block)
                check_interrupt()
                if progress is not None:
                    progress(k * dt)
            if not alive:
                break
    finally:  # the whole steps not handed over yet, also those before a failure
        if i:
            for w in writers:
                w(k0, block[:i])
    return k0 + i


def _unusual(
    status: float, k: int, dt: float, row: np.ndarray, nodes: StateNodes, terrain_m: float, where: Any
) -> None:
    """Raise for a step ``row_step.cosim_row`` did not do; return for one done near the ground, clear of it.

    The general loop's checks in its order (:meth:`StateNodes.check`: a state that is not finite,
    then the ground) on the whole sample, read again (the lite step reads only part of the state:
    a NaN it does not read reaches the forces a step later), then the inputs the instrument refused.
    """
    nodes.check(nodes.sample(k * dt), terrain_m, where)
    if status == 3.0:
        return
    h = dt if k else 0.0
    msg = bad_input_message(h, *(float(v) for v in (row[7], row[8], row[9], row[10], row[1], row[2])))
    raise ValueError(f"step {k} (t = {row[0]:.6f} s): {msg}")
