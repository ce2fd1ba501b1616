"""The gyro horizon as a JSBSim ``<system>``: the instrument built from JSBSim's own components.

``horizon export-system --out FILE`` writes it; any JSBSim aircraft that includes it with
``<system file="gyro_horizon"/>`` carries a Sperry-type horizon with no Python in the loop, and
publishes the same properties as the Python plugin (``instrumentation/gyro-horizon/...``).

The model is :mod:`horizon_plugin.instrument.gyro`'s: the spin axis (right, forward, up) in the level
frame that turns with the heading; ds/dt = Omega x s with Omega = (-r_y, r_x, psi-dot) and
r = eps sat(apparent vertical - tilt, alpha) per housing axis; the indicated roll and pitch are the
aircraft's attitude measured from the spin axis. The spin axis is integrated by three ``<pid>``
components doing second-order Adams-Bashforth steps (a JSBSim integrator's output lags its input
by a frame; the rate is extrapolated from this frame's and the previous one's); the Python
instrument is a fourth-order Runge-Kutta step that splits a step at a regime switch. The
indicated attitude and the tilt are computed every frame; the display-only outputs (degrees,
errors, tilt components, apparent-vertical tilt, regime, tumbled, serviceable) in a channel with
``execrate`` = ``display_rate`` (default 4: 30 Hz at 120 Hz), holding their values in between.

Timing: JSBSim runs Propagate first, then the systems, then the forces. Inside ``run()`` k the
system therefore sees the forces of frame k-1 (summed from frame k-1's state in the previous
``run()``) beside frame k's attitude; it delays the attitude one frame (``attitude/*`` is
Propagate's) and reads the heading rate as it is (``velocities/psidot-rad_sec`` is FGAuxiliary's,
which runs after the systems, so it still holds frame k-1's value), and steps the gyro on frame
k-1's state and forces. After ``run()`` k its outputs refer to frame k-1, one frame behind the state
JSBSim then holds (the Python plugin's published outputs refer to frame k); ``horizon run --native``
logs them beside frame k-1's truth. Measured against the Python instrument over every scenario:
within 1.7e-6 rad (``tests/test_native.py``).

Differences from the Python instrument, documented: the gimbal stops only set ``tumbled`` (the
spin axis is not dragged by the stop), and ``tumbled`` is not latched. ``<prefix>/cage`` = 1
holds the gyro erect (resets the integrators), as a caging knob would.

This module writes text; it imports nothing of JSBSim.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

from horizon_plugin.core import properties as P
from horizon_plugin.core.errors import UserInputError
from horizon_plugin.instrument.gyro import HorizonParams, rotor_state

__all__ = ["FT_PER_M", "check_property_path", "flightgear_interface", "system_xml", "write_system"]

FT_PER_M = 1.0 / 0.3048

#: Frames between runs of the display channel (``<channel execrate>``): 4 at JSBSim's 120 Hz is
#: 30 Hz, a display's rate. The outputs it computes (degrees, errors, axis tilts, the
#: apparent-vertical tilt, regime, tumbled, serviceable) hold their last value in between.
DISPLAY_EXECRATE = 4

#: A JSBSim property path: names of letters, digits, ``_`` and ``-`` joined by ``/``; a leading
#: ``/`` names the root of the property tree (inside FlightGear, the global tree rather than
#: ``/fdm/jsbsim``).
_PROPERTY_PATH = re.compile(r"/?[A-Za-z_][A-Za-z0-9_-]*(/[A-Za-z_][A-Za-z0-9_-]*)*")

#: FlightGear's tumble-norm measures the tumble in units of 45 deg of roll, deg.
FG_TUMBLE_UNIT_DEG = 45.0


def check_property_path(path: str, what: str) -> str:
    """``path`` if it is a JSBSim property path, else a :class:`UserInputError` naming ``what``.

    Parameters
    ----------
    path
        The property path (``instrumentation/gyro-horizon``; ``/instrumentation/...`` for the root).
    what
        How the error names it (an option, a parameter).

    Returns
    -------
    str
        ``path``.
    """
    if not isinstance(path, str) or not _PROPERTY_PATH.fullmatch(path):
        raise UserInputError(f"{what} {path!r}: expected a property path like {P.OUT_PREFIX}")
    return path


def flightgear_interface(prefix: str) -> bool:
    """True when ``prefix`` is FlightGear's attitude indicator's node: the system then speaks its names.

    Parameters
    ----------
    prefix
        The system's property prefix (a leading ``/`` allowed).

    Returns
    -------
    bool
        Whether the system takes FlightGear's inputs (``caged-flag``, ``serviceable``, the suction)
        and gives its outputs (``tumble-norm``, ``spin``) besides the project's.
    """
    return prefix.lstrip("/") == P.FG_ATTITUDE_INDICATOR


def _p(name: str) -> str:
    return f"<property>{name}</property>"


def _v(x: float) -> str:
    return f"<value>{x!r}</value>"


def system_xml(
    params: HorizonParams | None = None,
    prefix: str = P.OUT_PREFIX,
    *,
    display_rate: int = DISPLAY_EXECRATE,
    suction: str = P.VACUUM_SUCTION.name,
) -> str:
    """The ``<system>`` XML text for the given instrument parameters.

    Written with few components (each costs JSBSim a call per frame): sub-expressions are inlined,
    angle differences are wrapped with ``fmod(d + 3 pi, 2 pi) - pi`` (one evaluation of d).

    Parameters
    ----------
    params
        Instrument parameters (default: the paper's).
    prefix
        The property path the system publishes under (its outputs, ``internal/`` and ``cage``).
        FlightGear's attitude indicator's, ``instrumentation/attitude-indicator``
        (:func:`flightgear_interface`), gives it that instrument's interface: the inputs
        ``caged-flag`` (instead of ``cage``) and ``serviceable``, the outputs ``tumble-norm`` and
        ``spin`` (and no ``serviceable`` output), and always the rotor and air supply.
    display_rate
        The ``execrate`` of the display-only outputs' channel (1: every frame).
    suction
        The property the rotor reads its suction from, inHg (FlightGear's attitude indicator's
        ``suction`` setting, default ``systems/vacuum/suction-inhg``). The system declares it at
        -1 where no other system has: a negative suction is none measured, and the rotor then
        takes ``params.suction_inhg``. Read only with the rotor.

    Returns
    -------
    str
        The system file's text.
    """
    # display_rate: the display channel's execrate (1: every output every frame)
    if isinstance(display_rate, bool) or not isinstance(display_rate, int) or display_rate < 1:
        raise ValueError(f"display_rate: got {display_rate!r}, expected an integer >= 1 (frames)")
    p = params if params is not None else HorizonParams()
    if p.inertial_rotation or p.compensating_tilt_rad != 0.0:
        raise UserInputError(
            "the native system models the paper's instrument, its location and rotor options only: "
            f"inertial_rotation={p.inertial_rotation}, "
            f"compensating_tilt_rad={p.compensating_tilt_rad} are Python-only (horizon run without --native)"
        )
    check_property_path(prefix, "prefix")
    check_property_path(suction, "suction")
    fg = flightgear_interface(prefix)
    rotor = p.rotor_model or fg
    cage = f"{prefix}/{P.FG_CAGED_FLAG}" if fg else f"{prefix}/cage"
    eps, alpha = p.eps_per_s, p.alpha_rad
    fmin2 = (p.min_specific_force_m_s2 * FT_PER_M) ** 2
    i = f"{prefix}/internal"
    pi = math.pi
    deg = 180.0 / pi

    def fn(name: str, body: str) -> str:
        return f'    <fcs_function name="{name}">\n      <function>{body}</function>\n    </fcs_function>\n'

    def wrap(expr: str) -> str:
        return f"<difference><fmod><sum>{expr}{_v(3 * pi)}</sum>{_v(2 * pi)}</fmod>{_v(pi)}</difference>"

    def sat(expr: str) -> str:
        return f"<max>{_v(-alpha)}<min>{_v(alpha)}{expr}</min></max>"

    def sq(expr: str) -> str:
        return f"<product>{expr}{expr}</product>"

    P_ = _p
    out: list[str] = []
    a = out.append
    a('<?xml version="1.0"?>\n')
    a(
        "<!--\n  Sperry-type air-driven gyro horizon, generated by horizon_plugin (horizon export-system).\n"
        f"  eps = {eps:.6g} 1/s, alpha = {math.degrees(alpha):.6g} deg, "
        f"pitch stop {math.degrees(p.pitch_limit_rad):.6g} "
        f"deg, roll stop {math.degrees(p.roll_limit_rad):.6g} deg.\n"
        '  Include it in an aircraft with <system file="gyro_horizon"/> (file in the aircraft\'s Systems/).\n'
        f"  Outputs: {prefix}/indicated-roll-deg, indicated-pitch-deg, indicated-roll-rad, "
        "indicated-pitch-rad,\n"
        "  roll-error-deg, pitch-error-deg, roll-error-rad, pitch-error-rad, tilt-rad, tilt-deg, "
        "tilt-x-rad,\n"
        "  tilt-y-rad, apparent-vertical-tilt-rad, regime (1 I, 2 II, 3 III, 4 IV), "
        f"{_outputs_tail(fg, rotor)}.\n"
        f"{_inputs_comment(p, prefix, cage, suction, fg, rotor)}"
        "  Every frame: indicated-roll-rad, indicated-pitch-rad, tilt-rad; "
        f"every {display_rate} frame(s): the others.\n-->\n"
    )
    a(
        f'<system name="gyro-horizon">\n  <property value="0">{cage}</property>\n  <property '
        f'value="0">{i}/zero</property>\n'
    )
    if rotor:
        # the rotor's inputs and state: FlightGear's serviceable (1 by default), the suction (-1
        # where no other system declared it: none measured), the rotor's speed (fraction of full)
        # at the end of the step the integrators take next, and at the frame the outputs refer to
        # (stored by the last channel)
        if fg:
            a(f'  <property value="1">{prefix}/{P.FG_SERVICEABLE}</property>\n')
        n0 = repr(p.initial_rotor_speed_frac)
        eps0, _, _ = rotor_state(p, p.initial_rotor_speed_frac, 0.0, None)
        a(
            f'  <property value="-1">{suction}</property>\n'
            f'  <property value="{n0}">{i}/rotor-speed</property>\n'
            f'  <property value="{n0}">{i}/rotor-speed-shown</property>\n'
            f'  <property value="{eps0!r}">{i}/eps-prev</property>\n'
        )
    # Three channels (each component costs JSBSim a call per frame, about four
    # times an element of an expression, so components are few and sub-expressions are shared only
    # where it pays):
    # - "gyro horizon", every frame: the gyro's state and what is read from it each frame (the
    #   indicated roll and pitch in radians and the tilt E, the study's measure);
    # - "gyro horizon display", every `display_rate`-th frame (JSBSim's <channel execrate="N">: the
    #   channel's components run on every Nth frame, and on every frame while trimming; between runs
    #   their properties hold the last values): what is recomputable from the above and is only
    #   shown (degrees, errors, the axis tilts, the apparent-vertical tilt, regime, tumbled,
    #   serviceable);
    # - "gyro horizon inputs", every frame: stores this frame's attitude for the next frame.
    a('  <channel name="gyro horizon">\n')
    # the inputs of the previous frame, the one whose forces the system sees: the attitude (set by
    # Propagate, which has already run in this frame) is read from internal/phi and internal/theta,
    # which the last channel sets from attitude/* after every use in this frame (so they hold the
    # previous frame's attitude here); the heading rate is FGAuxiliary's, which runs after the
    # systems, so it still holds the previous frame's value and is read as it is
    phi, th, w = P_(f"{i}/phi"), P_(f"{i}/theta"), P_(P.PSI_DOT.name)
    cphi, sphi, cth, sth = f"<cos>{phi}</cos>", f"<sin>{phi}</sin>", f"<cos>{th}</cos>", f"<sin>{th}</sin>"
    # The spin axis s = (sx, sy, 1 + sz-int) is integrated by three <pid> components with only an
    # integral term of type ab2 (Adams-Bashforth 2: s += dt (3/2 ds/dt - 1/2 previous ds/dt)). They
    # run first in the frame, on the rate computed in the frame before, so that the rest of the
    # frame reads the spin axis at the instant of its inputs. This is the predictor of the former
    # export (trapezoidal integrators, the rate evaluated at the integrated axis carried a frame
    # ahead with the previous rate), which in exact arithmetic is this same recurrence, with the
    # indication read at the predicted axis instead of the trapezoidal one (a difference of
    # dt^2/2 d2s/dt2). The trigger (-cage) resets them to 0 (erect) while caged; pvdot names a
    # property that is 0, so that the (unused, kd = 0) derivative term is never 0/0 at dt = 0.
    for ax in ("x", "y", "z"):
        a(
            f'    <pid name="{i}/int-s{ax}">\n      <input>{i}/ds{ax}</input>\n'
            f'      <kp>0</kp>\n      <ki type="ab2">1</ki>\n      <kd>0</kd>\n'
            f"      <pvdot>{i}/zero</pvdot>\n      <trigger>-{cage}</trigger>\n    </pid>\n"
        )
    # sz = 1 + int-sz once (read by nine expressions)
    a(fn(f"{i}/sz", f"<sum>{_v(1.0)}{P_(f'{i}/int-sz')}</sum>"))
    sx, sy, sz = P_(f"{i}/int-sx"), P_(f"{i}/int-sy"), P_(f"{i}/sz")
    # the specific force's direction in the level frame, JSBSim's units (lbf; the tilts are ratios,
    # and the mass divides out of them): v1 (right), h-fwd (forward), up (instrument.apparent_vertical)
    fx, fy, fz = (P_(f.name) for f in (P.FX_TOTAL, P.FY_TOTAL, P.FZ_TOTAL))
    m = P_(P.MASS.name)
    if p.located:
        # the location option: F + m (w_dot x r + w x (w x r)) at the instrument's position r (ft),
        # with the previous frame's rates (internal/p, q, r, stored by the last channel) beside its
        # forces, and w_dot their change over that frame (as the Python instrument differences them)
        rates = [P_(f"{i}/{ax}") for ax in "pqr"]
        # w_dot: the rates' change over the frame; 0 at run_ic (dt = 0) and on the first frame after
        # it (internal/has-prev, set by the last channel once a frame with dt > 0 stored its rates), as
        # the Python instrument takes 0 on its first step
        dt = P_(P.DT.name)
        hp = P_(f"{i}/has-prev")
        accels = [
            f"<product>{hp}<quotient><difference>{P_(f'{i}/{ax}')}{P_(f'{i}/{ax}-prev')}</difference>"
            f"<max>{dt}{_v(1e-9)}</max></quotient></product>"
            for ax in "pqr"
        ]
        for name, force, terms in zip(
            ("fx", "fy", "fz"), (fx, fy, fz), _lever_terms(p.position_m, rates, accels)
        ):
            a(fn(f"{i}/{name}", f"<sum>{force}<product>{m}<sum>{terms}</sum></product></sum>"))
        fx, fy, fz = (P_(f"{i}/{name}") for name in ("fx", "fy", "fz"))
    a(fn(f"{i}/v1", f"<difference><product>{cphi}{fy}</product><product>{sphi}{fz}</product></difference>"))
    a(fn(f"{i}/v2", f"<sum><product>{sphi}{fy}</product><product>{cphi}{fz}</product></sum>"))
    v1, v2 = P_(f"{i}/v1"), P_(f"{i}/v2")
    # vanes erecting: |f|^2 > f_min^2 (|f|^2 = fx^2 + v1^2 + v2^2, the roll keeps the norm). Caging
    # is the integrators' reset (their trigger), which holds the axis erect whatever the rate
    a(fn(f"{i}/erect", f"<gt><sum>{sq(fx)}{sq(v1)}{sq(v2)}</sum><product>{_v(fmin2)}{m}{m}</product></gt>"))
    a(fn(f"{i}/h-fwd", f"<sum><product>{cth}{fx}</product><product>{sth}{v2}</product></sum>"))
    a(fn(f"{i}/up", f"<difference><product>{sth}{fx}</product><product>{cth}{v2}</product></difference>"))
    hf, up = P_(f"{i}/h-fwd"), P_(f"{i}/up")
    # the vane error about each housing axis, apparent vertical minus spin axis, wrapped:
    # atan2(a, up) - atan2(s, sz) = atan2(a sz - up s, up sz + a s), one atan2 and no wrap;
    # rx, ry = erect sat(error, alpha), rad (eps multiplies them in the rates)
    erect = P_(f"{i}/erect")

    def vane(a_: str, s_: str) -> str:
        err = (
            f"<atan2><difference><product>{a_}{sz}</product><product>{up}{s_}</product></difference>"
            f"<sum><product>{up}{sz}</product><product>{a_}{s_}</product></sum></atan2>"
        )
        return f"<product>{erect}{sat(err)}</product>"

    a(fn(f"{i}/rx", vane(v1, sx)))
    a(fn(f"{i}/ry", vane(hf, sy)))
    rx, ry = P_(f"{i}/rx"), P_(f"{i}/ry")
    e_ = _v(eps)
    if rotor:
        out.extend(_rotor_components(p, prefix, cage, suction, fg))
        e_ = P_(f"{i}/eps")
    # ds/dt = Omega x s, Omega = (-eps ry, eps rx, psi-dot)
    a(fn(f"{i}/dsx", f"<difference><product>{e_}{rx}{sz}</product><product>{w}{sy}</product></difference>"))
    a(fn(f"{i}/dsy", f"<sum><product>{w}{sx}</product><product>{e_}{ry}{sz}</product></sum>"))
    a(
        fn(
            f"{i}/dsz",
            f"<product>{_v(-1.0) + e_ if rotor else _v(-eps)}"
            f"<sum><product>{ry}{sy}</product><product>{rx}{sx}</product></sum></product>",
        )
    )
    # the indication: the aircraft's attitude measured from the spin axis. Both angles are ratios
    # of its components, so s is not normalized. (wx, -nwz) = R2(theta) (sy, sz), the gyro's up
    # rotated by the pitch; u = R1(phi) (sx, -nwz), and roll = atan2(-u_y, -u_z) = phi - g with
    # g = atan2(sx, nwz) (wrapped), so the roll error is -g; pitch = asin(wx / |s|) written as
    # atan2(wx, sqrt(sx^2 + nwz^2)) (|s|^2 = sx^2 + wx^2 + nwz^2)
    a(fn(f"{i}/nwz", f"<difference><product>{cth}{sz}</product><product>{sth}{sy}</product></difference>"))
    nwz = P_(f"{i}/nwz")
    wx = f"<sum><product>{cth}{sy}</product><product>{sth}{sz}</product></sum>"
    a(fn(f"{prefix}/indicated-roll-rad", wrap(f"<difference>{phi}<atan2>{sx}{nwz}</atan2></difference>")))
    a(fn(f"{prefix}/indicated-pitch-rad", f"<atan2>{wx}<sqrt><sum>{sq(sx)}{sq(nwz)}</sum></sqrt></atan2>"))
    a(fn(f"{prefix}/tilt-rad", f"<atan2><sqrt><sum>{sq(sx)}{sq(sy)}</sum></sqrt>{sz}</atan2>"))
    a("  </channel>\n")
    a(f'  <channel name="gyro horizon display" execrate="{display_rate}">\n')
    ir, ip = P_(f"{prefix}/indicated-roll-rad"), P_(f"{prefix}/indicated-pitch-rad")
    a(fn(f"{prefix}/roll-error-rad", f"<atan2><product>{_v(-1.0)}{sx}</product>{nwz}</atan2>"))
    a(fn(f"{prefix}/pitch-error-rad", f"<difference>{ip}{th}</difference>"))
    a(fn(f"{prefix}/tilt-x-rad", f"<atan2>{sx}{sz}</atan2>"))
    a(fn(f"{prefix}/tilt-y-rad", f"<atan2>{sy}{sz}</atan2>"))
    for name in ("indicated-roll", "indicated-pitch", "roll-error", "pitch-error", "tilt"):
        a(fn(f"{prefix}/{name}-deg", f"<product>{_v(deg)}{P_(f'{prefix}/{name}-rad')}</product>"))
    a(
        fn(
            f"{prefix}/apparent-vertical-tilt-rad",
            f"<atan2><sqrt><sum>{sq(v1)}{sq(hf)}</sum></sqrt>{up}</atan2>",
        )
    )
    # regime from the saturation flags at the indicated axis: I 1, II 2 (y), III 3 (both), IV 4 (x);
    # a port is saturated when |sat(error)| reaches alpha, i.e. |rx| >= alpha (rx is 0 when not erecting)
    xs = f"<ge><abs>{rx}</abs>{_v(alpha)}</ge>"
    ys = f"<ge><abs>{ry}</abs>{_v(alpha)}</ge>"
    a(
        fn(
            f"{prefix}/regime",
            f"<sum>{_v(1.0)}{ys}<product>{xs}<difference>{_v(3.0)}<product>{_v(2.0)}{ys}</product>"
            "</difference></product></sum>",
        )
    )
    # tumbled: a gimbal stop hit, or (rotor) the rotor too slow to hold a vertical
    shown = P_(f"{i}/rotor-speed-shown")
    slow = f"<lt>{shown}{_v(p.min_rotor_speed_frac)}</lt>" if rotor else ""
    a(
        fn(
            f"{prefix}/tumbled",
            f"<or><gt><abs>{ip}</abs>{_v(p.pitch_limit_rad)}</gt>"
            f"<gt><abs>{ir}</abs>{_v(p.roll_limit_rad)}</gt>{slow}</or>",
        )
    )
    if not fg:  # FlightGear's serviceable is an input
        a(fn(f"{prefix}/serviceable", f"<not>{P_(f'{prefix}/tumbled')}</not>"))
    if rotor:
        a(fn(f"{prefix}/{P.FG_SPIN}", f"<max>{_v(0.0)}<min>{_v(1.0)}{shown}</min></max>"))
    if fg:
        # FlightGear's tumble-norm: its indicated roll is the true roll plus 45 deg times it, so
        # here the roll error over 45 deg, within [-1, 1]
        err = f"<quotient>{P_(f'{prefix}/roll-error-deg')}{_v(FG_TUMBLE_UNIT_DEG)}</quotient>"
        a(fn(f"{prefix}/{P.FG_TUMBLE_NORM}", f"<max>{_v(-1.0)}<min>{_v(1.0)}{err}</min></max>"))
    a("  </channel>\n")
    a('  <channel name="gyro horizon inputs">\n')
    a(fn(f"{i}/phi", P_(P.ROLL.name)))
    a(fn(f"{i}/theta", P_(P.PITCH.name)))
    if rotor:
        # the speed at the frame the next run()'s outputs refer to (this run's step's end)
        a(fn(f"{i}/rotor-speed-shown", P_(f"{i}/rotor-speed")))
        a(fn(f"{i}/eps-prev", P_(f"{i}/eps-step")))
    if p.located:
        for ax, rate in zip("pqr", (P.P, P.Q, P.R)):
            a(fn(f"{i}/{ax}-prev", P_(f"{i}/{ax}")))
            a(fn(f"{i}/{ax}", P_(rate.name)))
        # the rates were stored in a frame that ran (dt > 0): the next frame may difference them
        a(fn(f"{i}/has-prev", f"<gt>{P_(P.DT.name)}{_v(0.0)}</gt>"))
    a("  </channel>\n</system>\n")
    return "".join(out)


def _rotor_components(p: HorizonParams, prefix: str, cage: str, suction: str, fg: bool) -> list[str]:
    """The rotor and air supply (:func:`horizon_plugin.instrument.gyro.rotor_state`), as components."""
    i = f"{prefix}/internal"
    s_ = _p(suction)
    # none measured (negative): the given suction
    measured = f"<ifthen><lt>{s_}{_v(0.0)}</lt>{_v(p.suction_inhg)}{s_}</ifthen>"
    n, ratio, dt = _p(f"{i}/rotor-speed"), _p(f"{i}/suction-ratio"), _p(P.DT.name)
    rate = f"<ifthen><gt>{ratio}{n}</gt>{_v(1.0 / p.spin_up_time_s)}{_v(1.0 / p.run_down_time_s)}</ifthen>"
    speed = (
        f"<sum>{ratio}<product><difference>{n}{ratio}</difference>"
        f"<exp><product>{_v(-1.0)}{dt}{rate}</product></exp></product></sum>"
    )
    if fg:
        speed = f"<ifthen>{_p(f'{prefix}/{P.FG_SERVICEABLE}')}{speed}{_v(0.0)}</ifthen>"
    # caged: the speed held, as FlightGear's caged instrument holds its gyro (and as the Python
    # instrument starts at its initial speed when JSBSim, which cages it while trimming, frees it)
    speed = f"<ifthen>{_p(cage)}{n}{speed}</ifthen>"
    eps = (
        f"<ifthen><lt>{n}{_v(p.min_rotor_speed_frac)}</lt>{_v(0.0)}"
        f"<quotient><product>{_v(p.eps_per_s)}{ratio}</product>{n}</quotient></ifthen>"
    )

    def fn(name: str, body: str) -> str:
        return f'    <fcs_function name="{name}">\n      <function>{body}</function>\n    </fcs_function>\n'

    return [
        fn(f"{i}/suction-ratio", f"<quotient>{measured}{_v(p.normal_suction_inhg)}</quotient>"),
        fn(f"{i}/rotor-speed", speed),
        fn(f"{i}/eps-step", eps),
        fn(f"{i}/eps", f"<product>{_v(0.5)}<sum>{_p(f'{i}/eps-step')}{_p(f'{i}/eps-prev')}</sum></product>"),
    ]


def _outputs_tail(fg: bool, rotor: bool) -> str:
    """The header comment's last outputs."""
    if fg:
        return "tumbled; FlightGear's tumble-norm, spin"
    return "tumbled, serviceable, spin" if rotor else "tumbled, serviceable"


def _inputs_comment(p: HorizonParams, prefix: str, cage: str, suction: str, fg: bool, rotor: bool) -> str:
    """The header comment's inputs."""
    if not rotor:
        return f"  Input: {cage} (1 holds the gyro erect).\n"
    line = f"  Inputs: {cage} (1 holds the gyro erect)"
    if fg:
        line += f", {prefix}/{P.FG_SERVICEABLE} (0 stops the rotor)"
    return line + f",\n  {suction} (inHg; {p.suction_inhg:.6g} where none is measured).\n"


def _lever_terms(r_m: tuple[float, float, float], rates: list[str], accels: list[str]) -> list[str]:
    """``w_dot x r + w x (w x r)`` per body axis as JSBSim sums of monomials (r in ft, no zero terms)."""
    x, y, z = (v * FT_PER_M for v in r_m)
    p_, q_, r_ = rates
    pd, qd, rd = accels
    axes = (
        ((z, qd), (-y, rd), (y, p_, q_), (-x, q_, q_), (-x, r_, r_), (z, p_, r_)),
        ((x, rd), (-z, pd), (z, q_, r_), (-y, r_, r_), (-y, p_, p_), (x, p_, q_)),
        ((y, pd), (-x, qd), (x, p_, r_), (-z, p_, p_), (-z, q_, q_), (y, q_, r_)),
    )
    out = []
    for terms in axes:
        body = "".join(f"<product>{_v(t[0])}{''.join(t[1:])}</product>" for t in terms if t[0] != 0.0)
        out.append(body or _v(0.0))
    return out


def write_system(
    path: str | Path,
    params: HorizonParams | None = None,
    prefix: str = P.OUT_PREFIX,
    *,
    suction: str = P.VACUUM_SUCTION.name,
) -> Path:
    """Write :func:`system_xml` to ``path`` (the file an aircraft includes from its Systems/ folder).

    Parameters
    ----------
    path
        The file to write.
    params
        Instrument parameters (default: the paper's).
    prefix
        The property path the system publishes under (``instrumentation/attitude-indicator``:
        FlightGear's attitude indicator's interface, see :func:`system_xml`).
    suction
        The property the rotor reads its suction from, inHg.

    Returns
    -------
    Path
        ``path``.
    """
    p = Path(path)
    p.write_text(system_xml(params, prefix, suction=suction))
    return p
