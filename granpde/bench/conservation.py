r"""Discrete conservation checks on any :class:`~granpde.analysis.couette.CouetteSolution`.

Three balances, each computed from the kernel's face fluxes and wall values
(:attr:`CouetteSolution.faces`, the wall slip speed, temperature and fraction)
with the dissipation and the Johnson-Jackson wall terms recomputed from the
model's closures (:meth:`Model.coefficients`), so the check is independent of
the kernel's own bookkeeping of those terms.

**Torque.** The steady θ-momentum equation says :math:`G = r^2\tau_{r\theta}`
is the same on every face; the kernel is in flux form, so the discrete
statement is exact up to the solver residual:
:math:`G_n - G_0 = \sum_i r_i^2 h\,\rho_s\nu_i\,\partial_t u_i`.

**Inventory.** A fill-confined cell holds :math:`\sum_i r_i h\,\nu_i /
\sum_i r_i h` at the fill (a constraint row of the steady solver).

**Energy.** With :math:`\omega_i = u_i/r_i` the cell angular velocities,
:math:`\dot\gamma_k = r_k(\omega_k-\omega_{k-1})/h` on an interior face, so
:math:`\tau_k\dot\gamma_k\,r_k h = G_k(\omega_k - \omega_{k-1})`. On a wall
face the kernel evaluates the shear rate over the half cell between the wall
and the first centre: define the *material's* wall angular velocity
:math:`\omega^m_{in} = \omega_0 - h\dot\gamma_0/(2r_0)` (and
:math:`\omega^m_{out} = \omega_{n-1} + h\dot\gamma_n/(2r_n)`); it equals the
wall's own angular velocity for a no-slip wall, and differs from it by the
slip :math:`u_{sl}/r` at a Johnson-Jackson wall. With the face weights
:math:`h_f = h/2` on the two walls and :math:`h` inside, the sum telescopes:

.. math::

    \text{(mechanical)}\qquad
    \sum_f (H_f + F_f)\, r_f h_f = G\,(\omega^m_{out} - \omega^m_{in}),

where :math:`H_f = \mu_{kc}\dot\gamma^2` is the face's shear heating and
:math:`F_f = \tau_f\dot\gamma` its frictional work (faces["heating"],
faces["friction_work"]; with ``frictional_heating`` the heating row holds
:math:`H_f + F_f` and :math:`F_f` is no separate loss). The temperature
equation of cell :math:`i` times :math:`r_i h`, summed (the cell heating is the
volume-weighted mean of its two faces, i.e. the same trapezoid weights), gives

.. math::

    \text{(thermal)}\qquad
    \sum_f H_f\,r_f h_f - \sum_i \gamma_i\,r_i h + (Q_n - Q_0) = 0,

:math:`Q = r\kappa\,\partial_rT` the heat-flux faces (Johnson-Jackson walls:
:math:`Q = \pm r(k_{JJ}u_{sl}^2 - \gamma_w)`). At a slipping wall the stress
times the slip is :math:`k_{JJ}u_{sl}^2` exactly (the kernel solves
:math:`\tau(\dot\gamma) = k_{JJ}(s - h\dot\gamma/2)`), which is the slip
heating of the Johnson-Jackson energy condition. Together, the **global
energy balance** (per radian and unit height, W/m):

.. math::

    G_n\omega^w_{out} - G_0\omega^w_{in}
    = \underbrace{\sum_i\gamma_i r_i h}_{\text{collisional dissipation}}
    + \underbrace{\sum_f F_f r_f h_f}_{\text{frictional work}}
    + \underbrace{\sum_{JJ\ walls} r_w\gamma_w}_{\text{wall dissipation}}
    + \underbrace{\sum_{\text{other slip walls}} r_w|\tau_w|u_{sl}}_{\text{slip work lost}}
    + \underbrace{Q_{out}}_{\text{wall heat loss}},

the last two being the slip work at slipping walls without the Johnson-Jackson
energy condition (it does not return as heat) and the heat conducted out
through fixed-temperature walls.

All three close to the solver's residual (``residual_bound`` reports the
amount the residual itself explains, from the kernel's rates).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from .. import core


@dataclass(frozen=True)
class Balance:
    """One conservation statement: two sides, and their relative mismatch.

    Attributes:
        name: ``"torque"``, ``"inventory"``, ``"mechanical_work"``,
            ``"thermal"`` or ``"energy"``.
        lhs, rhs: the two sides (SI units as in the module docstring).
        relative_error: |lhs - rhs| / scale.
        scale: the magnitude the mismatch is measured against.
        residual_bound: the mismatch the solver's remaining residual explains
            (relative, same scale); ``nan`` where not computed.
        terms: the named terms of the balance.
    """

    name: str
    lhs: float
    rhs: float
    relative_error: float
    scale: float
    residual_bound: float = float("nan")
    terms: dict | None = None

    def ok(self, rtol: float) -> bool:
        return bool(np.isfinite(self.relative_error) and self.relative_error <= rtol)

    def as_dict(self) -> dict:
        return asdict(self)


def _rates(sol) -> np.ndarray:
    out = np.empty_like(sol.state.data)
    sol.pde.kernel.rates(np.ascontiguousarray(sol.state.data), out)
    return out


def _walls(sol) -> dict:
    """Wall data of the kernel: slip speed, temperature, fraction, per side.

    The kernel's wall array holds (slip speed, temperature, nu[, packing gap]) per
    wall, inner then outer; the stride is read from its length.
    """
    w = np.asarray(sol._fluxes[1])
    k = w.size // 2
    return {side: {"slip_speed": float(w[i * k]), "temperature": float(w[i * k + 1]),
                   "nu": float(w[i * k + 2])}
            for i, side in enumerate(("inner", "outer"))}


def torque_balance(sol) -> Balance:
    """Spread of the torque r^2 tau over all faces, relative to its magnitude."""
    g = np.asarray(sol.faces["torque"])
    scale = float(np.max(np.abs(g)))
    spread = float(np.max(g) - np.min(g))
    s, r, h = sol.scene, sol.r, sol.pde.h
    explained = float(np.sum(np.abs(r**2 * h * s.density * sol.nu * _rates(sol)[0])))
    return Balance("torque", float(g[0]), float(g[-1]), spread / scale, scale, explained / scale,
                   {"min": float(np.min(g)), "max": float(np.max(g))})


def inventory_balance(sol) -> Balance | None:
    """Mean solids fraction against the fill (None for a pressure-confined cell)."""
    fill = sol.scene.fill
    if fill is None:
        return None
    mean = sol.inventory()
    return Balance("inventory", mean, fill, abs(mean - fill) / fill, fill, 0.0)


def energy_terms(sol) -> dict[str, float]:
    """All terms of the mechanical, thermal and global energy balances (W/m, per radian)."""
    s, m = sol.scene, sol.scene.model
    rho, d, nu_max = s.density, s.diameter, m.nu_max
    faces, r, rf, h = sol.faces, sol.r, sol.pde.r_faces, sol.pde.h
    n = s.cells
    u, temp, nu = sol.u_theta, sol.temperature, sol.nu
    g = np.asarray(faces["torque"])
    rate = np.asarray(faces["shear_rate"])
    hf = np.full(n + 1, h)
    hf[[0, -1]] = 0.5 * h
    omega = u / r
    om_mat_in = omega[0] - 0.5 * h * rate[0] / rf[0]
    om_mat_out = omega[-1] + 0.5 * h * rate[-1] / rf[-1]
    om_w_in, om_w_out = s.wall_speed / s.r_inner, s.outer_speed / s.r_outer
    walls = _walls(sol)
    c = m.coefficients(nu)
    dissipation = float(np.sum(rho * temp**1.5 * c["F_gamma"] / d * r * h))
    heating = float(np.sum(np.asarray(faces["heating"]) * rf * hf))
    friction = float(np.sum(np.asarray(faces["friction_work"]) * rf * hf))
    wall_dissipation = 0.0
    slip_work_lost = 0.0
    wall_heat_loss = 0.0
    slip_work = 0.0
    q = np.asarray(faces["heat_flux"])
    for side, wall, k, sgn in (("inner", s.inner, 0, -1.0), ("outer", s.outer, n, 1.0)):
        w = walls[side]
        r_w = rf[k]
        tau_w = abs(g[k]) / r_w**2
        if wall.slips:
            slip_work += r_w * tau_w * w["slip_speed"]
        if wall.temperature == "johnson_jackson":
            g0 = float(m.coefficients(np.array([w["nu"]]))["g0"][0])
            wall_dissipation += r_w * core.jj_wall_dissipation(
                1.0 - wall.wall_restitution**2, rho, w["nu"], g0, w["temperature"], nu_max)
        else:
            if wall.slips:
                slip_work_lost += r_w * tau_w * w["slip_speed"]
            if wall.temperature == "fixed":
                # heat flowing out of the material through this wall
                wall_heat_loss += -sgn * float(q[k])
    return {
        "wall_power": float(g[-1] * om_w_out - g[0] * om_w_in),
        "material_work": float(0.5 * (g[0] + g[-1]) * (om_mat_out - om_mat_in)),
        "heating": heating,
        "friction_work": friction,
        "dissipation": dissipation,
        "wall_dissipation": wall_dissipation,
        "slip_work": slip_work,
        "slip_work_lost": slip_work_lost,
        "wall_heat_loss": wall_heat_loss,
        "heat_flux_net": float(q[-1] - q[0]),
    }


def energy_balances(sol) -> dict[str, Balance]:
    """The mechanical-work, thermal and global energy balances."""
    t = energy_terms(sol)
    s, r, h = sol.scene, sol.r, sol.pde.h
    scale = max(abs(t["wall_power"]), 1e-300)
    rates = _rates(sol)
    # heat-equation residual in W/m: sum of r h 1.5 rho nu dT/dt
    thermal_res = float(np.sum(np.abs(r * h * 1.5 * s.density * sol.nu * rates[1])))
    mech_res = float(np.sum(np.abs(r**2 * h * s.density * sol.nu * rates[0])))
    om_span = abs(s.wall_speed / s.r_inner - s.outer_speed / s.r_outer)
    # frictional work is part of the heating where the model switches it into the source
    lost = 0.0 if sol.scene.model.options.get("frictional_heating") else t["friction_work"]
    mech = t["heating"] + lost
    out = {
        "mechanical_work": Balance(
            "mechanical_work", mech, t["material_work"],
            abs(mech - t["material_work"]) / scale, scale, mech_res * om_span / scale, t),
        "thermal": Balance(
            "thermal", t["heating"] + t["heat_flux_net"], t["dissipation"],
            abs(t["heating"] + t["heat_flux_net"] - t["dissipation"]) / scale, scale,
            thermal_res / scale, t),
    }
    losses = (t["dissipation"] + lost + t["wall_dissipation"]
              + t["slip_work_lost"] + t["wall_heat_loss"])
    out["energy"] = Balance(
        "energy", t["wall_power"], losses, abs(t["wall_power"] - losses) / scale, scale,
        (thermal_res + mech_res * om_span) / scale, t)
    return out


def check_all(sol) -> dict[str, Balance]:
    """Torque, inventory (fill scenes) and the three energy balances of a solution."""
    out = {"torque": torque_balance(sol)}
    inv = inventory_balance(sol)
    if inv is not None:
        out["inventory"] = inv
    out.update(energy_balances(sol))
    return out


def physical(sol) -> dict[str, bool]:
    """No NaN, T > 0, 0 < nu < nu_max everywhere."""
    data = np.asarray(sol.state.data)
    return {
        "finite": bool(np.all(np.isfinite(data))),
        "temperature_positive": bool(np.all(sol.temperature > 0)),
        "nu_in_range": bool(np.all(sol.nu > 0) and np.all(sol.nu < sol.scene.model.nu_max)),
    }


def summary(sol) -> dict[str, float]:
    """Relative errors of all balances (and the residual bounds), as plain numbers."""
    out = {}
    for name, b in check_all(sol).items():
        out[name] = b.relative_error
        out[f"{name}_residual_bound"] = b.residual_bound
    return out
