"""The co-simulation's producers: JSBSim stepped, the instrument coupled each step, blocks of rows yielded.

Each step reads JSBSim's frame through pre-bound getters, turns it into the step's sample row
(:func:`~horizon_plugin.loop.row_step.sample_row`, the one SI conversion and state check), steps
the instrument and publishes its indication into the property tree
(:meth:`~horizon_plugin.flight.tree.StateNodes.publisher`) before the next ``run()``. The rows go
into a preallocated block of a simulated second's steps, which the one loop
(:func:`horizon_plugin.loop.runner.drive`) hands to the sinks: a run killed outright (SIGKILL,
power) loses up to about two simulated seconds of its log; an interrupt loses nothing.

:func:`compiled_blocks` is the common case: the compiled instrument without an option that
transforms its inputs, the whole step in one compiled call (:func:`~horizon_plugin.loop.row_step.cosim_row`),
no per-step Python object. :func:`step_blocks` is the per-step callback of the options and of
``--native`` (the exported system runs inside JSBSim's next ``run()``): it builds the step's
:class:`~horizon_plugin.core.samples.FdmSample` from the row, steps the instrument object on it and
writes the same row. Both log the same numbers bit for bit (``tests/test_lean_loop.py``).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from typing import Any

import numpy as np

from horizon_plugin.core.samples import FdmSample
from horizon_plugin.instrument.compiled import CompiledGyroHorizon
from horizon_plugin.instrument.gyro import HorizonOutput, bad_input_message
from horizon_plugin.instrument.rows import ROW_SIZE, samples_from_rows, step_row
from horizon_plugin.loop.row_step import cosim_row, cosim_row_lite, published_row, set_scale
from horizon_plugin.loop.runner import steps_per_block

from .tree import StateNodes

__all__ = ["compiled_blocks", "step_blocks"]

#: A producer's blocks: ``(first_step, rows)``.
Blocks = Iterator[tuple[int, np.ndarray]]


def compiled_blocks(
    cosim: Any, nodes: StateNodes, instrument: CompiledGyroHorizon, full: bool = True
) -> Blocks:
    """Fly ``cosim``'s steps with the compiled instrument coupled, a block of rows at a time.

    Parameters
    ----------
    cosim
        The loaded :class:`~horizon_plugin.flight.cosim.Cosim` (its FDM, step count and errors).
    nodes
        The FDM's state and output nodes.
    instrument
        The compiled instrument, stepped in place.
    full
        Read and record everything (:func:`~horizon_plugin.loop.row_step.cosim_row`: for a log or a
        kept flight); ``False`` reads only the instrument's inputs and the height
        (:func:`~horizon_plugin.loop.row_step.cosim_row_lite`: the other columns are NaN).

    Yields
    ------
    (int, numpy.ndarray)
        The block's first step and its rows (one buffer, reused); a failure mid-block first yields
        the whole steps before it.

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
    per_block = steps_per_block(dt)
    block = np.zeros((per_block, ROW_SIZE))
    ws = instrument.workspace
    terrain_m = cosim.ground_floor_m(nodes)
    factors, ground_m = nodes.scale(terrain_m)
    set_scale(ws, factors, ground_m, dt, per_block)
    scratch = np.zeros((per_block, ROW_SIZE))
    g0, g1, g2, g3, g4, g5, g6, g7, g8, g9, g10, g11, g12, g13, g14, g15, g16, g17, g18, g19 = nodes.raw
    l0, l1, l2, l3, l4, l5, l6, l7 = nodes.lite
    vac = nodes.suction
    publish = nodes.publisher()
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
                _unusual(r[0], k, dt, block[i], nodes, ws, scratch, where)
            publish(r)
            i += 1
            if i == per_block:
                first, k0, i = k0, k0 + i, 0
                yield first, block
            if not alive:
                break
    except GeneratorExit:
        raise
    except BaseException:
        if i:  # the whole steps not handed over yet
            yield k0, block[:i]
        raise
    if i:
        yield k0, block[:i]


def step_blocks(
    cosim: Any,
    nodes: StateNodes,
    step: Callable[[int, float, FdmSample], HorizonOutput],
    native: Any = None,
) -> Blocks:
    """Fly ``cosim``'s steps with an instrument object (or the native system) coupled, a block at a time.

    Step ``k`` reads the frame into its row, checks it, builds its sample, steps the instrument
    (``step(k, dt_s, sample)``) and writes the same row; the Python instrument's indication is
    published at once. With ``native`` the step runs JSBSim's next frame itself (the system runs
    inside it, on this frame's state and forces), so the producer does not run it again, and the
    system publishes its own outputs.

    Parameters
    ----------
    cosim
        The loaded :class:`~horizon_plugin.flight.cosim.Cosim`.
    nodes
        The FDM's state and output nodes.
    step
        The instrument's step, or the native one.
    native
        The native step (its ``alive`` says whether the script goes on), ``None`` for the Python instrument.

    Yields
    ------
    (int, numpy.ndarray)
        As :func:`compiled_blocks`.
    """
    fdm = cosim.fdm
    dt = float(fdm.get_delta_t())
    where = cosim.scenario.path
    per_block = steps_per_block(dt)
    block = np.zeros((per_block, ROW_SIZE))
    ws = nodes.workspace(cosim.ground_floor_m(nodes), dt, per_block)
    publish = None if native is not None else nodes.publisher()
    k0 = i = 0
    alive = True
    try:
        for k in range(cosim.n_steps()):
            if k > 0 and native is None:
                alive = cosim.run_frame(k)
            nodes.check(nodes.read_row(ws, block, k), k * dt, where)
            s = samples_from_rows(block[i : i + 1])[0]
            out = step(k, dt, s)
            row = block[i]
            row[:] = step_row(s, out)
            if publish is not None:
                publish(published_row(row))
            if native is not None:
                alive = native.alive
            i += 1
            if i == per_block:
                first, k0, i = k0, k0 + i, 0
                yield first, block
            if not alive:
                break
    except GeneratorExit:
        raise
    except BaseException:
        if i:
            yield k0, block[:i]
        raise
    if i:
        yield k0, block[:i]


def _unusual(
    status: float,
    k: int,
    dt: float,
    row: np.ndarray,
    nodes: StateNodes,
    ws: np.ndarray,
    scratch: np.ndarray,
    where: Any,
) -> None:
    """Raise for a step ``row_step.cosim_row`` did not do; return for one done near the ground, clear of it.

    The run's checks in their order (:meth:`StateNodes.check`: a state that is not finite, then the
    ground) on the whole frame, read again into ``scratch`` (the lite step reads only part of the
    state: a NaN it does not read reaches the forces a step later), then the inputs the
    instrument refused.
    """
    nodes.check(nodes.read_row(ws, scratch, k), k * dt, where)
    if status == 3.0:
        return
    h = dt if k else 0.0
    msg = bad_input_message(h, *(float(v) for v in (row[7], row[8], row[9], row[10], row[1], row[2])))
    raise ValueError(f"step {k} (t = {row[0]:.6f} s): {msg}")
