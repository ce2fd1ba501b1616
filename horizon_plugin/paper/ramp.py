"""The paper's idealized turn entry fed to the general instrument, with no flight dynamics.

Level flight for a lead-in, then the turn rate grows linearly, ``mu' = c t``
(the linear-ramp assumption), with the bank of a coordinated level turn
(eq. (5) for case a, constant angle of attack; eq. (6) for case b, constant
speed) until the chosen bank is reached; then a steady coordinated level
turn. The instrument's inputs are those of the ideal coordinated turn: the
heading rate, the specific force ``(0, 0, -g / cos(phi))`` in body axes and
the attitude (roll phi, pitch 0).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Sequence
from dataclasses import asdict, dataclass

import numpy as np

from horizon_plugin.core.errors import UserInputError
from horizon_plugin.core.samples import FdmSample
from horizon_plugin.instrument.gyro import HorizonParams
from horizon_plugin.loop.runner import (
    BlockSink,
    Collector,
    RollInSummary,
    drive,
    instrument_step,
    sample_blocks,
)

from . import model as paper

__all__ = [
    "DEFAULT_DT_S",
    "DEFAULT_LEAD_IN_S",
    "RAMP_ALTITUDE_M",
    "RampSpec",
    "ramp_blocks",
    "run_description",
    "run_ramp",
    "samples",
    "state_at",
]

#: Default step, s (JSBSim's default rate, 120 Hz).
DEFAULT_DT_S = 1.0 / 120.0
#: Default level lead-in before the roll-in, s.
DEFAULT_LEAD_IN_S = 2.0
#: Altitude written into ramp logs (the ramp has no atmosphere), m.
RAMP_ALTITUDE_M = 2000.0


@dataclass(frozen=True)
class RampSpec:
    """A linear-ramp turn entry.

    Parameters
    ----------
    c_rad_s2
        Ramp rate of the turn rate, rad/s^2 (> 0).
    case
        ``"a"`` constant angle of attack, ``"b"`` constant speed.
    bank_deg
        Bank of the steady turn, deg (0 < bank < 90).
    duration_s
        Total simulated time including the lead-in, s.
    left
        A left turn (negative bank and turn rate) instead of a right one.
    dt_s
        Step, s.
    lead_in_s
        Level flight before the roll-in, s (the gyro starts erect).
    v_m_s, g_m_s2
        Level-flight speed and gravity (the paper's 300 km/h and 9.8 m/s^2).
    """

    c_rad_s2: float
    case: str
    bank_deg: float
    duration_s: float
    left: bool = False
    dt_s: float = DEFAULT_DT_S
    lead_in_s: float = DEFAULT_LEAD_IN_S
    v_m_s: float = paper.V_PAPER_M_S
    g_m_s2: float = paper.G_PAPER_M_S2

    def __post_init__(self) -> None:
        def bad(name: str, value: object, expected: str) -> UserInputError:
            return UserInputError(f"{name} = {value!r}: expected {expected}")

        for name, expected in (
            ("c_rad_s2", "a positive number (rad/s^2)"),
            ("duration_s", "a positive time (s)"),
            ("dt_s", "a positive step (s)"),
            ("v_m_s", "a positive speed (m/s)"),
            ("g_m_s2", "a positive gravity (m/s^2)"),
        ):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise bad(name, v, expected)
        if self.case not in ("a", "b"):
            raise bad("case", self.case, "'a' (constant angle of attack) or 'b' (constant speed)")
        if not (isinstance(self.bank_deg, (int, float)) and 0 < self.bank_deg < 90):
            raise bad("bank_deg", self.bank_deg, "a bank between 0 and 90 deg")
        if not (math.isfinite(self.lead_in_s) and 0 <= self.lead_in_s < self.duration_s):
            raise bad(
                "lead_in_s",
                self.lead_in_s,
                f"a lead-in >= 0 s and shorter than duration_s = {self.duration_s}",
            )
        if self.dt_s > 0.1:
            raise bad("dt_s", self.dt_s, "a step of at most 0.1 s")

    @property
    def roll_in_time_s(self) -> float:
        """Time from the roll-in start to the steady bank, s."""
        return paper.c_for_bank(self.bank_deg, 1.0, self.case, self.v_m_s, self.g_m_s2) / self.c_rad_s2  # type: ignore[arg-type]

    @property
    def steps(self) -> int:
        """Number of steps after the initial sample."""
        return int(round(self.duration_s / self.dt_s))

    def to_dict(self) -> dict[str, object]:
        """The spec as a JSON-ready dict (field name to value, SI units and deg as in the names)."""
        return asdict(self)


def state_at(spec: RampSpec, t_s: float) -> FdmSample:
    """The ideal coordinated turn at time ``t_s`` from the start of the run.

    Parameters
    ----------
    spec
        The ramp.
    t_s
        Time from the run start, s.

    Returns
    -------
    FdmSample
        Attitude, heading rate and specific force of the ideal turn (no controls).
    """
    return _state(spec, t_s, spec.roll_in_time_s, None)


def _state(spec: RampSpec, t_s: float, t1: float, held: float | None) -> FdmSample:
    """:func:`state_at`, given the roll-in time ``t1`` and the steady bank ``held`` (the bank at
    ``t1``, computed once for a run's samples; ``None``: computed here)."""
    sign = -1.0 if spec.left else 1.0
    tau = t_s - spec.lead_in_s
    c = spec.c_rad_s2
    g = spec.g_m_s2
    if tau <= 0.0:
        bank = 0.0
        rate = 0.0
        roll_rate = 0.0
        heading = 0.0
    else:
        te = min(tau, t1)
        if held is not None and te == t1:
            bank = held
        else:
            bank = float(paper.bank_rad(te, c, spec.case, spec.v_m_s, g))  # type: ignore[arg-type]
        rate = c * te
        heading = 0.5 * c * te * te + (rate * (tau - t1) if tau > t1 else 0.0)
        if tau < t1:
            # d(bank)/dt from tan(theta) = V1 mu' / g, differentiated numerically at +-1 us
            h = 1e-6
            lo = max(te - h, 0.0)
            hi = min(te + h, t1)
            roll_rate = (
                float(paper.bank_rad(hi, c, spec.case, spec.v_m_s, g))  # type: ignore[arg-type]
                - float(paper.bank_rad(lo, c, spec.case, spec.v_m_s, g))  # type: ignore[arg-type]
            ) / (hi - lo)  # type: ignore[arg-type]
        else:
            roll_rate = 0.0
    cb = math.cos(bank)
    tas = paper.speed_m_s(bank, spec.case, spec.v_m_s)  # type: ignore[arg-type]
    phi = sign * bank
    w = sign * rate
    return FdmSample(
        t_s=t_s,
        roll_rad=phi,
        pitch_rad=0.0,
        heading_rad=(sign * heading) % (2.0 * math.pi),
        p_rad_s=sign * roll_rate,
        q_rad_s=w * math.sin(phi),
        r_rad_s=w * math.cos(phi),
        turn_rate_rad_s=w,
        specific_force_body_m_s2=(0.0, 0.0, -g / cb),
        tas_m_s=tas,
        altitude_m=RAMP_ALTITUDE_M,
        alpha_rad=0.0,
        beta_rad=0.0,
        load_factor=1.0 / cb,
        controls=None,
    )


def samples(spec: RampSpec) -> Iterator[FdmSample]:
    """The run's samples at ``k * dt_s``, k = 0 .. steps (time as an integer count of steps).

    Returns
    -------
    Iterator of FdmSample
        ``spec.steps + 1`` samples, the first at t = 0.
    """
    t1 = spec.roll_in_time_s
    held = float(paper.bank_rad(t1, spec.c_rad_s2, spec.case, spec.v_m_s, spec.g_m_s2))  # type: ignore[arg-type]
    for k in range(spec.steps + 1):
        yield _state(spec, k * spec.dt_s, t1, held)


def run_description(spec: RampSpec, params: HorizonParams) -> dict[str, object]:
    """The run description a ramp log carries (``run.json`` and the metadata).

    Parameters
    ----------
    spec
        The ramp.
    params
        The instrument parameters of the run.

    Returns
    -------
    dict
        Source ``"ramp"``, the step and roll-in start (s), the instrument and the ramp's fields.
    """
    return {
        "source": "ramp",
        "aircraft": None,
        "script": None,
        "dt_s": spec.dt_s,
        "roll_in_start_s": spec.lead_in_s,
        "instrument": params.to_dict(),
        "c_rad_s2": spec.c_rad_s2,
        "case": spec.case,
        "bank_deg": spec.bank_deg,
        "left": spec.left,
        "duration_s": spec.duration_s,
        "v_m_s": spec.v_m_s,
        "g_m_s2": spec.g_m_s2,
        "roll_in_time_s": spec.roll_in_time_s,
    }


def ramp_blocks(spec: RampSpec, params: HorizonParams | None = None) -> Iterator[tuple[int, np.ndarray]]:
    """The ramp through the instrument as the loop's blocks of rows (the producer).

    Parameters
    ----------
    spec
        The ramp.
    params
        Instrument parameters (default: the paper's).

    Returns
    -------
    Iterator of (int, numpy.ndarray)
        :func:`~horizon_plugin.loop.runner.sample_blocks` over :func:`samples`.
    """
    from horizon_plugin.instrument.compiled import make_instrument

    params = params if params is not None else HorizonParams()
    return sample_blocks(samples(spec), instrument_step(make_instrument(params)), spec.dt_s)


def run_ramp(
    spec: RampSpec,
    params: HorizonParams | None = None,
    sinks: Sequence[BlockSink] = (),
    progress: Callable[[float], None] | None = None,
) -> RollInSummary:
    """Fly the ramp through the instrument (the one loop), every block of rows to ``sinks``.

    Parameters
    ----------
    spec
        The ramp.
    params
        Instrument parameters (default: the paper's).
    sinks
        Further sinks (e.g. a log the caller opened with :func:`run_description`), before the
        summary's collector.
    progress
        Called with the simulated time after every block (a simulated second).

    Returns
    -------
    RollInSummary
        Bank and tilt one second after the roll-in start, and the largest tilt.
    """
    col = Collector()
    drive(ramp_blocks(spec, params), [*sinks, col], progress)
    return col.summary(spec.dt_s, spec.lead_in_s)
