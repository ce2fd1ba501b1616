"""The property tree as the co-simulation uses it: cached nodes for the state it reads, the
indication it publishes (a sink of the loop), and the native system's outputs."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from horizon_plugin.core import properties as P
from horizon_plugin.core.errors import RunFailedError
from horizon_plugin.core.samples import FdmSample
from horizon_plugin.instrument.gyro import REGIME_NAMES, HorizonOutput
from horizon_plugin.loop.row_step import LITE_INPUTS, RAW_INPUTS

__all__ = ["NativeOutputs", "PropertyTreeSink", "StateNodes", "create_output_properties"]


class StateNodes:
    """The state, forces and controls the instrument and the log need, read through cached nodes.

    Every read goes through a :class:`~horizon_plugin.core.properties.Prop` of the one table, and its
    ``to_si`` factor turns it into SI (the factors are bound once, outside the hot loop).
    """

    #: The truth read each step, in :class:`FdmSample` order (heading wrapped to [0, 2 pi)).
    STATE = (
        P.ROLL,
        P.PITCH,
        P.HEADING,
        P.P,
        P.Q,
        P.R,
        P.PSI_DOT,
        P.TAS,
        P.ALTITUDE,
        P.ALPHA,
        P.BETA,
        P.LOAD_FACTOR,
    )

    def __init__(self, fdm: Any) -> None:
        pm = fdm.get_property_manager()

        def node(name: str, create: bool = False) -> Any:
            n = pm.get_node(name, create)
            if n is None:
                raise RunFailedError(f"JSBSim property {name} does not exist for this aircraft")
            return n

        self._state = tuple(node(p.name).get_double_value for p in self.STATE)
        self._to_si = tuple(p.to_si for p in self.STATE)
        self._forces = tuple(node(p.name).get_double_value for p in (P.FX_TOTAL, P.FY_TOTAL, P.FZ_TOTAL))
        self._force_to_si = P.FX_TOTAL.to_si
        self._mass = node(P.MASS.name).get_double_value
        self._mass_to_si = P.MASS.to_si
        # normalized control positions where the aircraft defines them, else the commands (created
        # at 0 where the vehicle has none, e.g. a ball's throttle: nothing commands it)
        self._controls = tuple(
            (node(pos.name) if pm.hasNode(pos.name) else node(cmd.name, True)).get_double_value
            for pos, cmd in (
                (P.AILERON_POS, P.AILERON_CMD),
                (P.ELEVATOR_POS, P.ELEVATOR_CMD),
                (P.RUDDER_POS, P.RUDDER_CMD),
                (P.THROTTLE_POS, P.THROTTLE_CMD),
            )
        )
        #: the vacuum system's suction, where the aircraft has one (the rotor option's input)
        self._vac = (
            node(P.VACUUM_SUCTION.name).get_double_value if pm.hasNode(P.VACUUM_SUCTION.name) else None
        )
        #: the raw getters in :data:`~horizon_plugin.loop.row_step.RAW_INPUTS` order (JSBSim's units)
        self.raw = (*self._state, *self._forces, self._mass, *self._controls)
        #: the getters of :data:`~horizon_plugin.loop.row_step.LITE_INPUTS`, in its order
        self.lite = tuple(dict(zip(RAW_INPUTS, self.raw))[name] for name in LITE_INPUTS)
        #: the suction's getter, ``None`` where the aircraft has no vacuum system
        self.suction = self._vac
        self._agl = node(P.ALTITUDE_AGL.name).get_double_value
        self._terrain = node(P.TERRAIN_ELEVATION.name).get_double_value
        self.out = [node(name, True) for name in P.OUT_PROPERTIES]

    def sample(self, t_s: float) -> FdmSample:
        """The state JSBSim holds now, with the forces of the same frame, as an SI sample at ``t_s``.

        Returns
        -------
        FdmSample
            The sample (SI units, body axes FRD).
        """
        # unrolled: the hot loop's reads, each through its node and its Prop's SI factor
        g, c = self._state, self._to_si
        m_kg = self._mass() * self._mass_to_si
        inv_m = self._force_to_si / m_kg if m_kg > 0 else math.nan
        fx, fy, fz = self._forces
        u = self._controls
        vac = self._vac
        return FdmSample(
            t_s,
            g[0]() * c[0],
            g[1]() * c[1],
            (g[2]() * c[2]) % _TWO_PI,
            g[3]() * c[3],
            g[4]() * c[4],
            g[5]() * c[5],
            g[6]() * c[6],
            (fx() * inv_m, fy() * inv_m, fz() * inv_m),
            g[7]() * c[7],
            g[8]() * c[8],
            g[9]() * c[9],
            g[10]() * c[10],
            g[11]() * c[11],
            (u[0](), u[1](), u[2](), u[3]()),
            math.nan if vac is None else vac(),
        )

    def scale(self, terrain_m: float) -> tuple[np.ndarray, float]:
        """The SI factors of :attr:`raw`'s first 16 values and the ground-check altitude (for ``set_scale``).

        Parameters
        ----------
        terrain_m
            The terrain elevation read at the run's start, m.

        Returns
        -------
        (numpy.ndarray, float)
            The 12 state factors, the force factor three times and the mass factor; the altitude,
            m, at or below which :meth:`below_ground` must ask JSBSim.
        """
        f = self._force_to_si
        return np.array([*self._to_si, f, f, f, self._mass_to_si]), terrain_m + GROUND_CHECK_MARGIN_M

    def altitude_agl_m(self) -> float:
        """Height above the ground, m (JSBSim asks its ground model: ~3 us a read)."""
        return self._agl() * P.ALTITUDE_AGL.to_si

    def terrain_elevation_m(self) -> float:
        """The ground's elevation below the aircraft, m (read once a run: see :meth:`below_ground`)."""
        return self._terrain() * P.TERRAIN_ELEVATION.to_si

    def check(self, s: FdmSample, terrain_m: float, where: object) -> None:
        """Refuse a sample whose state is not finite, then one below the ground (the run's checks).

        Parameters
        ----------
        s
            This frame's sample.
        terrain_m
            The terrain elevation read at the run's start, m.
        where
            The scenario, for the message.

        Raises
        ------
        RunFailedError
            The flight diverged (a NaN or infinite state) or the aircraft hit the ground.
        """
        state_sum = (
            s.roll_rad + s.pitch_rad + s.heading_rad + s.p_rad_s + s.q_rad_s + s.r_rad_s + s.turn_rate_rad_s
        ) + (s.tas_m_s + s.altitude_m + s.alpha_rad + s.beta_rad + s.load_factor)
        if not math.isfinite(state_sum):  # any NaN or infinity makes the sum one
            raise RunFailedError(f"{where}: the flight diverged (NaN state) at t = {s.t_s:.3f} s")
        if self.below_ground(s, terrain_m):
            raise RunFailedError(f"{where}: the aircraft hit the ground at t = {s.t_s:.3f} s")

    def below_ground(self, s: FdmSample, terrain_m: float) -> bool:
        """Whether the aircraft of sample ``s`` is below the ground.

        JSBSim's height above ground costs a ground-model query (~3 us, a third of a frame), so it
        is read only within :data:`GROUND_CHECK_MARGIN_M` of the terrain elevation read at the
        start; higher up the sample's altitude alone shows the aircraft is clear of it.

        Parameters
        ----------
        s
            This frame's sample.
        terrain_m
            The terrain elevation read at the run's start, m.

        Returns
        -------
        bool
            The aircraft is below the ground.
        """
        if s.altitude_m - terrain_m > GROUND_CHECK_MARGIN_M:
            return False
        return self.altitude_agl_m() < 0.0


_TWO_PI = 2.0 * math.pi
#: Above the start's terrain elevation by more than this, m, the height above ground is not read.
GROUND_CHECK_MARGIN_M = 300.0


class NativeOutputs:
    """Reads the exported system's outputs as a :class:`HorizonOutput` (``horizon run --native``)."""

    def __init__(self, fdm: Any) -> None:
        pm = fdm.get_property_manager()
        self.nodes = []
        for name in P.NATIVE_OUTPUTS:
            node = pm.get_node(name, False)
            if node is None:
                raise RunFailedError(f"the native gyro-horizon system publishes no {name}")
            self.nodes.append(node)

    def read(self) -> HorizonOutput:
        """The exported system's outputs now, as the Python instrument would return them.

        Returns
        -------
        HorizonOutput
            The indication, errors and tilt (rad), the regime and the spin axis (normalized).
        """
        v = [n.get_double_value() for n in self.nodes]
        sx, sy, sz = v[10], v[11], 1.0 + v[12]
        norm = math.sqrt(sx * sx + sy * sy + sz * sz) or 1.0
        regime = min(max(int(round(v[8])), 1), len(REGIME_NAMES))
        return HorizonOutput(*v[:8], regime, v[9] > 0.5, (sx / norm, sy / norm, sz / norm))


def create_output_properties(fdm: Any) -> None:
    """Create the instrument's output properties (before a script is loaded, so its events can read them)."""
    pm = fdm.get_property_manager()
    for name in P.OUT_PROPERTIES:
        pm.get_node(name, True).set_double_value(0.0)


class PropertyTreeSink:
    """A sink of the loop: writes each step's indication into ``instrumentation/gyro-horizon/*``."""

    def __init__(self, nodes: StateNodes) -> None:
        self._set = tuple(n.set_double_value for n in nodes.out)

    def write_step(self, step: int, fdm: FdmSample, out: HorizonOutput) -> None:
        """Publish ``out`` (degrees and radians, the regime as 1-4, tumbled and serviceable).

        Parameters
        ----------
        step
            The step's index (unused).
        fdm
            The step's sample (unused: the tree holds the state already).
        out
            The instrument's output to publish.
        """
        s = self._set
        deg = _RAD_TO_DEG
        s[0](out.indicated_roll_rad * deg)
        s[1](out.indicated_pitch_rad * deg)
        s[2](out.indicated_roll_rad)
        s[3](out.indicated_pitch_rad)
        s[4](out.roll_error_rad * deg)
        s[5](out.pitch_error_rad * deg)
        s[6](out.tilt_rad)
        s[7](out.tilt_rad * deg)
        s[8](out.tilt_x_rad)
        s[9](out.tilt_y_rad)
        s[10](float(out.regime))
        s[11](1.0 if out.tumbled else 0.0)
        s[12](0.0 if out.tumbled else 1.0)


_RAD_TO_DEG = 1.0 / P.DEG_TO_RAD
