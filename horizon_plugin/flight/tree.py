"""The property tree as the co-simulation uses it: cached nodes for the state it reads, the
indication it publishes, and the native system's outputs."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from horizon_plugin.core import properties as P
from horizon_plugin.core.errors import RunFailedError
from horizon_plugin.core.samples import FdmSample
from horizon_plugin.instrument.compiled import SCALE_OFFSET, SCALE_SIZE
from horizon_plugin.instrument.gyro import REGIME_NAMES, HorizonOutput
from horizon_plugin.instrument.rows import ROW_SIZE, samples_from_rows
from horizon_plugin.loop.row_step import LITE_INPUTS, RAW_INPUTS, sample_row, set_scale

__all__ = ["NativeOutputs", "StateNodes", "create_output_properties"]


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

    def read_row(self, ws: np.ndarray, block: np.ndarray, k: int) -> float:
        """Step ``k``'s frame, read now, into the sample's columns of its row (``row_step.sample_row``).

        Parameters
        ----------
        ws
            A workspace whose scale :meth:`bind` or ``row_step.set_scale`` set.
        block
            The block of rows (row ``k % rows`` is written).
        k
            The step.

        Returns
        -------
        float
            ``sample_row``'s status (1.0: not finite; 3.0: near the ground, see :meth:`check`).
        """
        g = self.raw
        vac = self._vac
        return sample_row(
            ws, block, k, g[0](), g[1](), g[2](), g[3](), g[4](), g[5](), g[6](), g[7](), g[8](), g[9](),
            g[10](), g[11](), g[12](), g[13](), g[14](), g[15](), g[16](), g[17](), g[18](), g[19](),
            math.nan if vac is None else vac(),
        )  # fmt: skip

    def workspace(self, terrain_m: float, dt_s: float, rows: int) -> np.ndarray:
        """A workspace holding only the input scale, for :meth:`read_row` into a block of ``rows``.

        Parameters
        ----------
        terrain_m
            The terrain elevation read at the run's start, m (minus infinity: no ground check).
        dt_s
            The step, s.
        rows
            The block's rows.

        Returns
        -------
        numpy.ndarray
            The workspace.
        """
        ws = np.zeros(SCALE_OFFSET + SCALE_SIZE)
        factors, ground_m = self.scale(terrain_m)
        set_scale(ws, factors, ground_m, dt_s, rows)
        return ws

    def bind(self, dt_s: float, terrain_m: float) -> None:
        """Set up :meth:`sample`.

        Parameters
        ----------
        dt_s
            The step, s.
        terrain_m
            The terrain elevation read at the run's start, m (minus infinity: no ground check).
        """
        self._ws = self.workspace(terrain_m, dt_s, 1)
        self._one = np.zeros((1, ROW_SIZE))

    def sample(self, k: int) -> tuple[FdmSample, float]:
        """Step ``k``'s frame, read now, as an SI sample (after :meth:`bind`), and its status.

        Returns
        -------
        (FdmSample, float)
            The sample (SI units, body axes FRD, ``t_s = k * dt_s``) and :meth:`read_row`'s status.
        """
        status = self.read_row(self._ws, self._one, k)
        return samples_from_rows(self._one)[0], status

    def scale(self, terrain_m: float) -> tuple[np.ndarray, float]:
        """The SI factors of :attr:`raw`'s first 16 values and the ground-check altitude (``set_scale``'s).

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

    def check(self, status: float, t_s: float, where: object) -> None:
        """Refuse a frame whose state is not finite, then one below the ground (the run's checks).

        JSBSim's height above ground costs a ground-model query (~3 us, a third of a frame), so it
        is read only for a frame that :meth:`read_row` found within :data:`GROUND_CHECK_MARGIN_M`
        of the terrain elevation read at the start (status 3.0).

        Parameters
        ----------
        status
            :meth:`read_row`'s status for the frame.
        t_s
            The frame's time, s.
        where
            The scenario, for the message.

        Raises
        ------
        RunFailedError
            The flight diverged (a NaN or infinite state) or the aircraft hit the ground.
        """
        if status == 1.0:
            raise RunFailedError(f"{where}: the flight diverged (NaN state) at t = {t_s:.3f} s")
        if status == 3.0 and self.altitude_agl_m() < 0.0:
            raise RunFailedError(f"{where}: the aircraft hit the ground at t = {t_s:.3f} s")

    def publisher(self) -> Callable[[Sequence[float]], None]:
        """The publishing of one step's indication, bound to the output nodes.

        Returns
        -------
        callable
            ``publish(values)``: sets ``properties.OUT_PROPERTIES`` to ``values[1:14]``
            (``row_step.cosim_row``'s or ``row_step.published_row``'s tuple).
        """
        s0, s1, s2, s3, s4, s5, s6, s7, s8, s9, s10, s11, s12 = (n.set_double_value for n in self.out)

        def publish(r: Sequence[float]) -> None:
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

        return publish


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
