"""The one loop of every run: a producer's blocks of rows, the instrument stepped in them, to sinks.

A producer (the JSBSim co-simulation, the ramp, a replay, an import) yields blocks of consecutive
steps' rows (:data:`~horizon_plugin.instrument.rows.ROW_COLUMNS`), each step's sample and the
instrument's output for it; :func:`drive` hands every block to every sink (:class:`BlockSink`: the
log writer, the collector), honouring an interrupt between blocks. A producer that steps an
instrument object on samples builds its blocks with :func:`sample_blocks` (the per-step callback
that writes the same row); the co-simulation's compiled row step writes its rows directly.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from horizon_plugin.core.interrupts import check as check_interrupt
from horizon_plugin.core.samples import FdmSample, option_inputs
from horizon_plugin.instrument.gyro import HorizonOutput
from horizon_plugin.instrument.rows import ROW, ROW_SIZE, outputs_from_rows, samples_from_rows, step_row

from .manoeuvres import FlightColumns

__all__ = [
    "ROLL_IN_MIN_BANK_RAD",
    "ROLL_IN_WINDOW_S",
    "BlockSink",
    "Blocks",
    "Collector",
    "Instrument",
    "InstrumentStep",
    "RollInSummary",
    "drive",
    "instrument_step",
    "roll_in_missing",
    "sample_blocks",
    "step_instrument",
    "summarize",
]

#: One instrument step of the loop: ``(k, dt_s, sample) -> output``.
InstrumentStep = Callable[[int, float, FdmSample], HorizonOutput]


class Instrument(Protocol):
    """A gyro horizon the loop can step: the pure-Python reference or the compiled one."""

    def step(
        self,
        dt_s: float,
        turn_rate_rad_s: float,
        specific_force_x_m_s2: float,
        specific_force_y_m_s2: float,
        specific_force_z_m_s2: float,
        roll_rad: float,
        pitch_rad: float,
    ) -> HorizonOutput:
        """Advance by ``dt_s`` on one step's inputs and return the indication (see GyroHorizon.step).

        Parameters
        ----------
        dt_s
            The step, s (0: evaluate only).
        turn_rate_rad_s
            The heading rate the instrument senses.
        specific_force_x_m_s2, specific_force_y_m_s2, specific_force_z_m_s2
            The specific force in body axes, m/s^2.
        roll_rad, pitch_rad
            The true roll and pitch.

        Returns
        -------
        HorizonOutput
            The indicated attitude and the instrument's internal quantities.
        """
        ...


class BlockSink(Protocol):
    """Anything that takes a run's steps, a block of rows at a time (the log writer, a collector)."""

    def write_block(self, first_step: int, rows: np.ndarray) -> None:
        """Take the rows of steps ``first_step``, ``first_step + 1``, ... (copy what is kept).

        Parameters
        ----------
        first_step
            The index of the block's first step.
        rows
            ``(n, ROW_SIZE)`` rows (:data:`~horizon_plugin.instrument.rows.ROW_COLUMNS`); the
            producer reuses the buffer after the call.
        """


#: A producer's blocks: ``(first_step, rows)``, consecutive, in order.
Blocks = Iterable[tuple[int, np.ndarray]]


@dataclass(frozen=True)
class RollInSummary:
    """The numbers a user asks of a turn entry first (the command line's --json fields)."""

    steps: int
    dt_s: float
    roll_in_start_s: float
    bank_at_1s_deg: float
    E_1s_rad: float
    max_tilt_rad: float
    duration_s: float

    def to_dict(self) -> dict[str, float | int]:
        """The summary as a JSON-ready dict (field name to value, units as in the names)."""
        return {
            "steps": self.steps,
            "dt_s": self.dt_s,
            "roll_in_start_s": self.roll_in_start_s,
            "bank_at_1s_deg": self.bank_at_1s_deg,
            "E_1s_rad": self.E_1s_rad,
            "max_tilt_rad": self.max_tilt_rad,
            "duration_s": self.duration_s,
        }


def summarize(
    t_s: np.ndarray, roll_rad: np.ndarray, tilt_rad: np.ndarray, dt_s: float, roll_in_start_s: float
) -> RollInSummary:
    """Bank and tilt one second after the roll-in start (linear interpolation), and the max tilt.

    The bank is the absolute roll. Values past the end of the run are NaN.

    Parameters
    ----------
    t_s
        Time of each step from the run start, s.
    roll_rad
        The roll at each step, rad.
    tilt_rad
        The gyro's tilt E at each step, rad.
    dt_s
        The step, s.
    roll_in_start_s
        The roll-in start, s from the run start.

    Returns
    -------
    RollInSummary
        Steps, bank at 1 s (deg), E at 1 s and the max tilt (rad), the duration (s).
    """
    t1 = roll_in_start_s + 1.0
    n = int(t_s.size)
    if n and t_s[0] <= t1 <= t_s[-1]:
        bank1 = math.degrees(abs(float(np.interp(t1, t_s, roll_rad))))
        e1 = float(np.interp(t1, t_s, tilt_rad))
    else:
        bank1 = e1 = math.nan
    return RollInSummary(
        steps=max(n - 1, 0),
        dt_s=dt_s,
        roll_in_start_s=roll_in_start_s,
        bank_at_1s_deg=bank1,
        E_1s_rad=e1,
        max_tilt_rad=float(np.max(tilt_rad)) if n else math.nan,
        duration_s=float(t_s[-1] - t_s[0]) if n else 0.0,
    )


#: A roll-in has happened when the bank exceeds this within :data:`ROLL_IN_WINDOW_S` of its start, rad.
ROLL_IN_MIN_BANK_RAD = math.radians(5.0)
#: The time after the stated roll-in start within which the bank must pass the threshold, s.
ROLL_IN_WINDOW_S = 3.0


def roll_in_missing(t_s: np.ndarray, roll_rad: np.ndarray, roll_in_start_s: float) -> str | None:
    """Why a run's roll-in did not happen, or ``None`` when it did (or the run ended too early to say).

    A scenario states its roll-in start; the bank must pass 5 deg within 3 s of it (every
    scenario of the project reaches 20 deg within 1.2 s).

    Parameters
    ----------
    t_s
        Time of each step from the run start, s.
    roll_rad
        The roll at each step, rad.
    roll_in_start_s
        The scenario's roll-in start, s from the run start.

    Returns
    -------
    str or None
        A one-line reason, or ``None``.
    """
    t_end = roll_in_start_s + ROLL_IN_WINDOW_S
    if t_s.size == 0 or t_s[-1] < t_end:
        return None
    window = (t_s >= roll_in_start_s) & (t_s <= t_end)
    peak = float(np.max(np.abs(roll_rad[window]))) if window.any() else 0.0
    if peak >= ROLL_IN_MIN_BANK_RAD:
        return None
    return (
        f"the roll-in never happened: the bank stayed below {math.degrees(ROLL_IN_MIN_BANK_RAD):.0f} deg "
        f"(largest {math.degrees(peak):.3f} deg) in the {ROLL_IN_WINDOW_S:.0f} s after roll_in_start_s = "
        f"{roll_in_start_s:g} s"
    )


class Collector:
    """A sink that keeps the few columns a summary needs (and optionally everything).

    It takes a block of rows at a time (:meth:`write_block`); with ``keep_all`` the rows, and the
    samples and outputs built from them on first use (:attr:`fdm`, :attr:`out`), are there.
    """

    def __init__(self, keep_all: bool = False) -> None:
        self.keep_all = keep_all
        self._fdm: list[FdmSample] = []
        self._out: list[HorizonOutput] = []
        self._blocks: list[np.ndarray] = []
        self._rows: np.ndarray | None = None
        self._flight: np.ndarray | None = None

    def write_block(self, first_step: int, rows: np.ndarray) -> None:
        """Keep a block of rows (:data:`~horizon_plugin.instrument.rows.ROW_COLUMNS`): all of them with
        ``keep_all``, else the time, roll and tilt.

        Parameters
        ----------
        first_step
            The block's first step (unused: blocks come in order).
        rows
            ``(n, ROW_SIZE)`` rows (copied: the caller reuses the buffer).
        """
        self._rows = self._flight = None
        self._blocks.append(np.array(rows if self.keep_all else rows[:, FLIGHT_COLUMNS]))

    def flight(self) -> np.ndarray:
        """The kept steps' :data:`FLIGHT_COLUMN_NAMES` columns, ``(n, len(FLIGHT_COLUMNS))``."""
        if self._flight is None:  # built once until the next block (a long flight's columns are large)
            if not self._blocks:
                self._flight = np.empty((0, len(FLIGHT_COLUMNS)))
            else:
                b = np.concatenate(self._blocks)
                self._blocks = [b]  # one copy of the steps kept, not two
                self._flight = b[:, FLIGHT_COLUMNS] if self.keep_all else b
        return self._flight

    def flight_columns(self, terrain_m: float = math.nan) -> FlightColumns:
        """The kept steps as the columns a flight is analysed on (:mod:`~horizon_plugin.loop.manoeuvres`).

        Parameters
        ----------
        terrain_m
            The ground's elevation below the start, m (NaN: unknown).

        Returns
        -------
        FlightColumns
            One array per column.
        """
        b = self.flight()
        col = {name: b[:, i] for name, i in _FLIGHT_INDEX.items()}
        f = b[:, [_FLIGHT_INDEX[f"specific_force_{a}_m_s2"] for a in "xyz"]]
        return FlightColumns(
            **{k: v for k, v in col.items() if k in FlightColumns.__dataclass_fields__},
            specific_force_norm_m_s2=np.sqrt(np.sum(f * f, axis=1)),
            terrain_m=terrain_m,
        )

    def _summary_columns(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        b = self.flight()
        return b[:, 0], b[:, 1], b[:, _FLIGHT_INDEX["tilt_rad"]]

    @property
    def t_s(self) -> np.ndarray:
        """The steps' times, s."""
        return self._summary_columns()[0]

    @property
    def roll_rad(self) -> np.ndarray:
        """The steps' true roll, rad."""
        return self._summary_columns()[1]

    @property
    def tilt_rad(self) -> np.ndarray:
        """The steps' tilt E, rad."""
        return self._summary_columns()[2]

    @property
    def rows(self) -> np.ndarray:
        """Every step kept as a row (``keep_all``), ``(n, ROW_SIZE)``."""
        if self._rows is None:
            if self._blocks and self.keep_all:
                b = np.concatenate(self._blocks)
                self._blocks = [b]
                self._rows = b
            else:
                self._rows = np.empty((0, ROW_SIZE))
        return self._rows

    @property
    def fdm(self) -> list[FdmSample]:
        """The samples kept (``keep_all``)."""
        if self.keep_all and len(self._fdm) != len(self.rows):
            self._fdm = samples_from_rows(self.rows)
        return self._fdm

    @property
    def out(self) -> list[HorizonOutput]:
        """The outputs kept (``keep_all``)."""
        if self.keep_all and len(self._out) != len(self.rows):
            self._out = outputs_from_rows(self.rows)
        return self._out

    def summary(self, dt_s: float, roll_in_start_s: float) -> RollInSummary:
        """The roll-in summary of the steps collected so far.

        Parameters
        ----------
        dt_s
            The step, s.
        roll_in_start_s
            The roll-in start, s from the run start.

        Returns
        -------
        RollInSummary
            See :func:`summarize`.
        """
        t, roll, tilt = self._summary_columns()
        return summarize(t, roll, tilt, dt_s, roll_in_start_s)


#: The sample's and the output's fields a collector always keeps: what a summary, the flight's
#: manoeuvres and its whole-flight figures need (:mod:`~horizon_plugin.loop.manoeuvres`).
_FLIGHT_FDM_FIELDS = (
    "t_s", "roll_rad", "pitch_rad", "heading_rad", "p_rad_s", "q_rad_s", "r_rad_s", "tas_m_s", "altitude_m",
)  # fmt: skip
_FLIGHT_OUT_FIELDS = ("roll_error_rad", "pitch_error_rad", "tilt_rad")
#: The names of the columns a collector keeps, in order (the rows' names, ``rows.ROW``).
FLIGHT_COLUMN_NAMES = (
    *_FLIGHT_FDM_FIELDS,
    *(f"specific_force_{a}_m_s2" for a in "xyz"),
    *_FLIGHT_OUT_FIELDS,
    "tumbled",
)
#: Their indices in a row.
FLIGHT_COLUMNS = [ROW[name] for name in FLIGHT_COLUMN_NAMES]
_FLIGHT_INDEX = {name: i for i, name in enumerate(FLIGHT_COLUMN_NAMES)}


def _wants_extra_inputs(instrument: Instrument) -> bool:
    """Whether an option (location, inertial rotation, rotor) consumes the sample's extra inputs."""
    p = getattr(instrument, "params", None)
    return p is not None and p.transforms_inputs


def _at_step(k: int, s: FdmSample, exc: ValueError) -> ValueError:
    """The instrument's error with the step and its time added."""
    return ValueError(f"step {k} (t = {s.t_s:.6f} s): {exc}")


def step_instrument(instrument: Instrument, step: int, dt_s: float, s: FdmSample) -> HorizonOutput:
    """One instrument step on a sample; the first step (``step == 0``) only evaluates (dt = 0).

    Parameters
    ----------
    instrument
        The (Python or compiled) instrument.
    step
        The step's index.
    dt_s
        The step, s.
    s
        The step's sample.

    Returns
    -------
    HorizonOutput
        The indication at the end of the step.

    Raises
    ------
    ValueError
        The instrument's, with the step and its time added.
    """
    f = s.specific_force_body_m_s2
    h = 0.0 if step == 0 else dt_s
    try:
        if _wants_extra_inputs(instrument):
            # the options' extra inputs: body rates (their derivative differenced over the step),
            # heading, speed and height (no wind: the true airspeed is the speed over the ground)
            return instrument.step(
                h, s.turn_rate_rad_s, f[0], f[1], f[2], s.roll_rad, s.pitch_rad, **option_inputs(s)
            )
        return instrument.step(h, s.turn_rate_rad_s, f[0], f[1], f[2], s.roll_rad, s.pitch_rad)
    except ValueError as exc:
        raise _at_step(step, s, exc) from None


def instrument_step(instrument: Instrument) -> InstrumentStep:
    """The loop's step function for a (Python or compiled) instrument object.

    Whether an option wants the sample's extra inputs is decided once here, not every step.

    Returns
    -------
    InstrumentStep
        ``step(k, dt_s, sample)``: :func:`step_instrument`, or its plain call when no option
        wants the extra inputs.
    """
    if _wants_extra_inputs(instrument):

        def step(k: int, dt_s: float, s: FdmSample) -> HorizonOutput:
            return step_instrument(instrument, k, dt_s, s)

        return step
    inst_step = instrument.step

    def plain(k: int, dt_s: float, s: FdmSample) -> HorizonOutput:
        f = s.specific_force_body_m_s2
        try:
            return inst_step(
                0.0 if k == 0 else dt_s, s.turn_rate_rad_s, f[0], f[1], f[2], s.roll_rad, s.pitch_rad
            )
        except ValueError as exc:
            raise _at_step(k, s, exc) from None

    return plain


def sample_blocks(
    samples: Iterable[FdmSample], step: InstrumentStep, dt_s: float, per_block: int | None = None
) -> Iterator[tuple[int, np.ndarray]]:
    """A producer's blocks from its samples: the instrument stepped on each, the step's row written.

    The per-step callback of the one loop for an instrument object (the options, the reference):
    ``step(k, dt_s, sample)`` gives the output and :func:`~horizon_plugin.instrument.rows.step_row`
    the row. A failure mid-block first yields the whole steps before it, so the sinks hold them.

    Parameters
    ----------
    samples
        One :class:`FdmSample` per step, in order.
    step
        ``step(k, dt_s, sample)`` returns the instrument's output for step ``k``.
    dt_s
        The step, s.
    per_block
        Rows a block (default: a simulated second's).

    Yields
    ------
    (int, numpy.ndarray)
        The block's first step and its rows.
    """
    n = per_block if per_block is not None else steps_per_block(dt_s)
    rows: list[tuple[float, ...]] = []
    add = rows.append
    k0 = 0
    try:
        for k, s in enumerate(samples):
            add(step_row(s, step(k, dt_s, s)))
            if len(rows) == n:
                block = np.array(rows)
                rows.clear()
                yield k0, block
                k0 += n
    except GeneratorExit:
        raise
    except BaseException:
        if rows:
            yield k0, np.array(rows).reshape(-1, ROW_SIZE)
        raise
    if rows:
        yield k0, np.array(rows).reshape(-1, ROW_SIZE)


def steps_per_block(dt_s: float) -> int:
    """The rows of a block: one simulated second of steps (at least one).

    Returns
    -------
    int
        ``round(1 / dt_s)``, at least 1.
    """
    return max(1, int(round(1.0 / dt_s)))


def drive(
    blocks: Blocks,
    sinks: Iterable[BlockSink] = (),
    progress: Callable[[float], None] | None = None,
) -> int:
    """The one loop: hand each of a producer's blocks of rows to every sink.

    An interrupt (Ctrl-C, SIGTERM) is honoured before the first block and after each, so every
    sink holds whole steps.

    Parameters
    ----------
    blocks
        ``(first_step, rows)`` pairs, consecutive (the producer's; it may reuse its buffer).
    sinks
        Each gets ``write_block(first_step, rows)``.
    progress
        Called with the simulated time of each block's last step.

    Returns
    -------
    int
        The number of steps run.
    """
    writers = tuple(sink.write_block for sink in sinks)
    n = 0
    t = _T
    check_interrupt()  # before the first step too: a run interrupted as it starts writes nothing
    for first, rows in blocks:
        n = first + len(rows)
        for write in writers:
            write(first, rows)
        check_interrupt()
        if progress is not None:
            progress(float(rows[-1, t]))
    return n


_T = ROW["t_s"]
