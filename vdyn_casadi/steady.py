"""Steady-state lateral behaviour against speed, from the AD-linearised single-track model.

Everything here is computed from the nonlinear model of :mod:`vdyn_casadi.models.single_track`
by exact Jacobians, at many speeds in one mapped CasADi call; the book's closed forms
(:mod:`vdyn_casadi.closed_form`) are the independent check in the tests.

* derivatives of stability Y_beta ... N_delta (Eqs. 25.103, 25.107) as the Jacobians of the
  model's resultant force and moment;
* the gains (Eqs. 25.113-25.117): path curvature 1/(R delta), lateral acceleration
  V^2/(R delta), sideslip beta/delta and yaw velocity r/delta;
* understeer gradient K_us, absolute (Eq. 25.57: (g/a_y)(delta - delta_kin)) and incremental
  (Eq. 25.119, along a circle of fixed radius: K_us + (V/2) dK_us/dV), stability factor
  K = K_us/(g l) (Eq. 25.58);
* characteristic speed (1/(R delta) = 1/(2 l), Sect. 25.4) and critical speed (the first speed
  where an eigenvalue crosses into the right half-plane, Eq. 25.63);
* neutral-steer point x_N = N_beta/Y_beta and static margin x_N/l (Eqs. 25.121-25.122) with the
  Table 25.1 classification, and the neutral-steer speeds by both definitions (Eq. 25.118);
* the handling diagram (Fig. 25.13b).

Sign conventions: K_us > 0 understeer; x_N < 0 understeer (neutral-steer point behind the CG).
Above the critical speed of an oversteer vehicle there is no stable steady state: the gains are
NaN there and ``stable`` is False -- never a silent negative gain. Likewise where a driving
force reaches the friction limit mu_p F_z (``traction_limited``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np

from .models import single_track
from .models.model import Model
from .vehicle import Vehicle

KMH = 1 / 3.6


def _speeds(speeds) -> np.ndarray:
    v = np.atleast_1d(np.asarray(speeds, dtype=float))
    if v.ndim != 1 or v.size == 0:
        raise ValueError("speeds must be a non-empty 1-D sequence [m/s]")
    if np.any(~np.isfinite(v)) or np.any(v <= 0):
        raise ValueError(f"every speed must be finite and > 0 m/s (formulas divide by V), got "
                         f"min {np.nanmin(v):g}")
    return v


def _model(vehicle_or_model, derivatives: str, options=None) -> Model:
    if isinstance(vehicle_or_model, Model):
        return vehicle_or_model
    return single_track.model(vehicle_or_model, derivatives, options)


@dataclass(frozen=True)
class StabilityDerivatives:
    """Derivatives of stability against speed (Eqs. 25.103, 25.107), SI units, arrays (n,)."""

    speed: np.ndarray
    Y_beta: np.ndarray
    Y_r: np.ndarray
    Y_delta: np.ndarray
    N_beta: np.ndarray
    N_r: np.ndarray
    N_delta: np.ndarray

    def as_dict(self) -> dict[str, Any]:
        return {k: np.asarray(getattr(self, k)).tolist() for k in self.__dataclass_fields__}


@dataclass(frozen=True)
class Gains:
    """Steady-state gains against speed (Eqs. 25.114-25.117); NaN where ``stable`` is False.

    Attributes
    ----------
    speed : m/s
    curvature : 1/(R delta) [1/m]
    lat_acc : V^2/(R delta) [m/s^2 per rad]
    sideslip : beta/delta [-]
    yaw_rate : r/delta [1/s]
    stable : bool, all eigenvalues in the left half-plane
    traction_limited : bool, a longitudinal force reaches mu_p F_z on some axle (Eq. 25.136):
        no cornering stiffness left, gains NaN
    """

    speed: np.ndarray
    curvature: np.ndarray
    lat_acc: np.ndarray
    sideslip: np.ndarray
    yaw_rate: np.ndarray
    stable: np.ndarray
    traction_limited: np.ndarray

    def as_dict(self) -> dict[str, Any]:
        return {k: np.asarray(getattr(self, k)).tolist() for k in self.__dataclass_fields__}


@dataclass(frozen=True)
class Understeer:
    """Understeer gradient against speed [rad] and stability factor [s^2/m^2]."""

    speed: np.ndarray
    absolute: np.ndarray      # K_us of Eq. 25.57
    incremental: np.ndarray   # Eq. 25.119 at constant radius
    stability_factor: np.ndarray  # K = K_us/(g l), Eq. 25.58

    def as_dict(self) -> dict[str, Any]:
        return {k: np.asarray(getattr(self, k)).tolist() for k in self.__dataclass_fields__}


@dataclass(frozen=True)
class NeutralSteerPoint:
    """Neutral-steer point and static margin at one speed (Eqs. 25.121-25.122, Table 25.1)."""

    speed: float
    x_N: float            # m, positive ahead of the CG
    static_margin: float  # x_N / l
    behaviour: str        # "understeer", "neutral" or "oversteer" (sign of N_beta)

    def as_dict(self) -> dict[str, Any]:
        return dict(self.__dict__)


@dataclass(frozen=True)
class HandlingDiagram:
    """Handling diagram along a circle of radius R (Fig. 25.13b): a_y against delta_kin - delta."""

    radius: float
    speed: np.ndarray
    lat_acc: np.ndarray
    delta: np.ndarray
    delta_kin_minus_delta: np.ndarray

    def as_dict(self) -> dict[str, Any]:
        return {k: np.asarray(getattr(self, k)).tolist() for k in self.__dataclass_fields__}


def steady_function(model: Model) -> ca.Function:
    """CasADi Function p -> (curvature, sideslip, yaw, detA, maxre_proxy, dcurv_dV) for delta.

    Symbolic in the whole parameter vector, so d(gain)/d(V) and d(gain)/d(any path) are exact.
    Straight running (x = 0, u = 0) is the operating point.
    """
    cache = model.info.get("_cache", {})
    if "steady" in cache:
        return cache["steady"]
    p = ca.SX.sym("p", len(model.p_names))
    x0 = ca.DM.zeros(model.nx)
    u0 = ca.DM.zeros(model.nu)
    xs = ca.SX.sym("x", model.nx)
    us = ca.SX.sym("u", model.nu)
    xdot, y = model.f(xs, us, p)
    n = 2  # lateral state and yaw rate: the steady state of the first two states
    a_full = ca.substitute(ca.jacobian(xdot, xs), ca.vertcat(xs, us), ca.vertcat(x0, u0))
    b_full = ca.substitute(ca.jacobian(xdot, us), ca.vertcat(xs, us), ca.vertcat(x0, u0))
    a = a_full[:n, :n]
    b = b_full[:n, model.u_names.index("delta")]
    xss = -ca.solve(a, b)
    v = p[model.p_names.index("V")]
    if model.x_names[0] == "beta":
        beta = xss[0]
    else:
        beta = xss[0] / v
    r = xss[1]
    curv = r / v
    det = ca.det(a)
    tr = ca.trace(a)
    # friction left on every axle under its longitudinal force: 1 - (F_x/(mu_p F_z))^2 > 0
    y0 = ca.substitute(y, ca.vertcat(xs, us), ca.vertcat(x0, u0))
    mu = p[model.p_names.index("tyre.mu_p")]
    margins = [1 - (y0[model.y_names.index(f"F_x_{i}")] /
                    (mu * y0[model.y_names.index(f"F_z_{i}")])) ** 2
               for i in range(1, len(model.info["vehicle"].axles) + 1)]
    out = [curv, beta, r, det, tr, ca.jacobian(curv, p)[model.p_names.index("V")],
           ca.mmin(ca.vertcat(*margins))]
    fn = ca.Function("steady_gains", [p], out, ["p"],
                     ["curvature", "sideslip", "yaw_rate", "detA", "traceA", "dcurv_dV",
                      "grip_margin"])
    cache["steady"] = fn
    return fn


def _eval_steady(model: Model, speeds: np.ndarray, p=None) -> dict[str, np.ndarray]:
    base = p if isinstance(p, np.ndarray) else model.params(p)
    pm = np.repeat(base[:, None], speeds.size, axis=1)
    pm[model.p_names.index("V"), :] = speeds
    res = steady_function(model).map(speeds.size)(pm)
    names = ("curvature", "sideslip", "yaw_rate", "detA", "traceA", "dcurv_dV", "grip_margin")
    return {k: np.array(r).ravel() for k, r in zip(names, res)}


def derivatives_of_stability(vehicle: Vehicle | Model, speeds, derivatives: str = "complete",
                             options=None, p=None) -> StabilityDerivatives:
    """Y_beta, Y_r, Y_delta, N_beta, N_r, N_delta against speed (Eqs. 25.103, 25.107).

    The Jacobians of the model's resultant side force ``F_y`` and yaw moment ``M_z`` with
    respect to beta, r and delta at straight running (a beta-state model is required).
    """
    model = _model(vehicle, derivatives, options)
    if model.x_names[0] != "beta":
        raise ValueError("derivatives_of_stability needs a model with the beta state")
    v = _speeds(speeds)
    jac = model.linearise_map(v, p=p)
    iy, im = model.index("F_y", "y"), model.index("M_z", "y")
    ib, ir, idl = model.index("beta"), model.index("r"), model.index("delta", "u")
    c, d = jac["C"], jac["D"]
    return StabilityDerivatives(speed=v, Y_beta=c[:, iy, ib], Y_r=c[:, iy, ir],
                                Y_delta=d[:, iy, idl], N_beta=c[:, im, ib], N_r=c[:, im, ir],
                                N_delta=d[:, im, idl])


def gains(vehicle: Vehicle | Model, speeds, derivatives: str = "complete", options=None,
          p=None) -> Gains:
    """The four steady-state gains against speed (Eqs. 25.114-25.117), one mapped call."""
    model = _model(vehicle, derivatives, options)
    v = _speeds(speeds)
    s = _eval_steady(model, v, p)
    # 2 states: stable <=> det(A) > 0 and trace(A) < 0 (Routh-Hurwitz)
    stable = (s["detA"] > 0) & (s["traceA"] < 0)
    grip = s["grip_margin"] > 0
    nan = np.where(stable & grip, 1.0, np.nan)
    curv = s["curvature"] * nan
    return Gains(speed=v, curvature=curv, lat_acc=curv * v ** 2, sideslip=s["sideslip"] * nan,
                 yaw_rate=s["yaw_rate"] * nan, stable=stable, traction_limited=~grip)


def understeer(vehicle: Vehicle | Model, speeds, derivatives: str = "complete", options=None,
               p=None) -> Understeer:
    """Understeer gradient, absolute (Eq. 25.57) and incremental (Eq. 25.119), against speed.

    K_us = (g/a_y)(delta - delta_kin) = g (1/curvature_gain - l)/V^2 [rad]; the incremental
    value along a circle of constant radius (a_y = V^2/R) is K_us + (V/2) dK_us/dV, with the
    derivative by AD.
    """
    model = _model(vehicle, derivatives, options)
    v = _speeds(speeds)
    s = _eval_steady(model, v, p)
    base = p if isinstance(p, np.ndarray) else model.params(p)
    g = base[model.p_names.index("meta.g")]
    wheelbase = kinematic_wheelbase(model, p)
    curv, dcurv = s["curvature"], s["dcurv_dV"]
    k_abs = g * (1.0 / curv - wheelbase) / v ** 2
    # dK/dV = g [ -dcurv/curv^2 / V^2 - 2 (1/curv - l) / V^3 ]
    dk = g * (-dcurv / curv ** 2 / v ** 2 - 2.0 * (1.0 / curv - wheelbase) / v ** 3)
    k_inc = k_abs + 0.5 * v * dk
    return Understeer(speed=v, absolute=k_abs, incremental=k_inc,
                      stability_factor=k_abs / (g * wheelbase))


def kinematic_wheelbase(model: Model, p=None) -> float:
    """Equivalent wheelbase l = lim_{V->0} 1/(1/(R delta)) [m] (Eq. 25.1).

    For two axles it is x_1 - x_2 exactly; for more axles (e.g. a tandem, Fig. 25.1) the
    kinematic limit of the model, evaluated at V = 1 mm/s.
    """
    car = model.info["vehicle"]
    base = p if isinstance(p, np.ndarray) else model.params(p)
    x = [base[model.p_names.index(f"axles[{i}].x")] for i in range(len(car.axles))]
    if len(x) == 2:
        return float(x[0] - x[1])
    return float(1.0 / _eval_steady(model, np.array([1e-3]), p)["curvature"][0])


def _first_root(fun, speeds: np.ndarray, values: np.ndarray) -> float | None:
    """First sign change of ``values`` on the grid, refined by bisection on ``fun``."""
    sign = np.sign(values)
    idx = np.nonzero(sign[:-1] * sign[1:] < 0)[0]
    if idx.size == 0:
        return None
    lo, hi = speeds[idx[0]], speeds[idx[0] + 1]
    flo = values[idx[0]]
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        fm = fun(mid)
        if np.sign(fm) == np.sign(flo):
            lo, flo = mid, fm
        else:
            hi = mid
        if hi - lo < 1e-9 * hi:
            break
    return 0.5 * (lo + hi)


def critical_speed(vehicle: Vehicle | Model, derivatives: str = "complete", options=None,
                   v_max: float = 500 * KMH, p=None) -> float | None:
    """First speed [m/s] above which the straight running is unstable (Eq. 25.63), or None.

    Found on a 1 km/h grid up to ``v_max`` and refined to 1e-9 relative on det(A) (the real
    eigenvalue through zero) or trace(A) (an oscillatory pair), whichever comes first.
    """
    model = _model(vehicle, derivatives, options)
    grid = np.arange(1.0, v_max * 3.6 + 1.0, 1.0) * KMH
    s = _eval_steady(model, grid, p)
    out = []
    for key in ("detA", "traceA"):
        sgn = 1.0 if key == "detA" else -1.0
        vals = sgn * s[key]
        out.append(_first_root(lambda vv, k=key, sg=sgn: sg * _eval_steady(
            model, np.array([vv]), p)[k][0], grid, vals))
    roots = [r for r in out if r is not None]
    return min(roots) if roots else None


def characteristic_speed(vehicle: Vehicle | Model, derivatives: str = "complete", options=None,
                         v_max: float = 500 * KMH, p=None) -> float | None:
    """Speed [m/s] where 1/(R delta) = 1/(2 l) (Sect. 25.4), None if never reached (oversteer).

    With constant derivatives it equals sqrt(g l / K_us) of Eq. 25.62.
    """
    model = _model(vehicle, derivatives, options)
    half = 0.5 / kinematic_wheelbase(model, p)
    grid = np.arange(1.0, v_max * 3.6 + 1.0, 1.0) * KMH
    s = _eval_steady(model, grid, p)
    stable = (s["detA"] > 0) & (s["traceA"] < 0)
    # past a critical speed the gain goes through infinity to negative values: not a V_char
    vals = np.where(stable, s["curvature"] - half, np.nan)
    return _first_root(lambda vv: _eval_steady(model, np.array([vv]), p)["curvature"][0] - half,
                       grid, vals)


def neutral_steer_speeds(vehicle: Vehicle | Model, derivatives: str = "complete", options=None,
                         v_max: float = 500 * KMH, p=None) -> dict[str, float | None]:
    """Neutral-steer speeds: ``absolute`` (K_us = 0, point B of Fig. 25.20) and ``incremental``
    (d(1/(R delta))/dV = 0, Eq. 25.118, point A), each None if not in (1 km/h, v_max]."""
    model = _model(vehicle, derivatives, options)
    grid = np.arange(1.0, v_max * 3.6 + 1.0, 1.0) * KMH

    def kus(vv):
        return understeer(model, np.atleast_1d(vv), p=p).absolute

    def dcurv(vv):
        return _eval_steady(model, np.atleast_1d(vv), p)["dcurv_dV"]

    return {"absolute": _first_root(lambda vv: kus(vv)[0], grid, kus(grid)),
            "incremental": _first_root(lambda vv: dcurv(vv)[0], grid, dcurv(grid))}


@dataclass(frozen=True)
class StaticMargin:
    """Neutral-steer point and static margin against speed (Eqs. 25.121-25.122)."""

    speed: np.ndarray
    x_N: np.ndarray            # m, positive ahead of the CG (x_N < 0: understeer)
    static_margin: np.ndarray  # x_N / l

    def as_dict(self) -> dict[str, Any]:
        return {k: np.asarray(getattr(self, k)).tolist() for k in self.__dataclass_fields__}


def static_margin(vehicle: Vehicle | Model, speeds, derivatives: str = "complete", options=None,
                  p=None) -> StaticMargin:
    """x_N = N_beta/Y_beta and x_N/l against speed, one mapped call (Eqs. 25.121-25.122)."""
    model = _model(vehicle, derivatives, options)
    d = derivatives_of_stability(model, speeds, p=p)
    x_n = d.N_beta / d.Y_beta
    return StaticMargin(speed=d.speed, x_N=x_n, static_margin=x_n / kinematic_wheelbase(model, p))


def neutral_steer_point(vehicle: Vehicle | Model, speed: float, derivatives: str = "complete",
                        options=None, p=None) -> NeutralSteerPoint:
    """x_N = N_beta / Y_beta (Eq. 25.121) and static margin x_N / l (Eq. 25.122) at a speed."""
    model = _model(vehicle, derivatives, options)
    d = derivatives_of_stability(model, [speed], p=p)
    wheelbase = kinematic_wheelbase(model, p)
    x_n = float(d.N_beta[0] / d.Y_beta[0])
    n_beta = float(d.N_beta[0])
    scale = max(abs(float(d.Y_beta[0])) * wheelbase, 1.0)
    if abs(n_beta) <= 1e-12 * scale:
        behaviour = "neutral"
    else:
        behaviour = "understeer" if n_beta > 0 else "oversteer"
    return NeutralSteerPoint(speed=float(speed), x_N=x_n, static_margin=x_n / wheelbase,
                             behaviour=behaviour)


def handling_diagram(vehicle: Vehicle | Model, radius: float, speeds,
                     derivatives: str = "complete", options=None, p=None) -> HandlingDiagram:
    """a_y = V^2/R against delta_kin - delta along a circle of radius R [m] (Fig. 25.13b).

    delta = (1/R) / (1/(R delta)), delta_kin = l/R (linearised kinematic angle, Eq. 25.1).
    """
    if not radius > 0:
        raise ValueError(f"radius = {radius!r} m must be > 0")
    model = _model(vehicle, derivatives, options)
    g = gains(model, speeds, p=p)
    delta = (1.0 / radius) / g.curvature
    return HandlingDiagram(radius=float(radius), speed=g.speed, lat_acc=g.speed ** 2 / radius,
                           delta=delta,
                           delta_kin_minus_delta=kinematic_wheelbase(model, p) / radius - delta)
