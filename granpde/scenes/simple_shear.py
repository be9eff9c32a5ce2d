r"""Homogeneous simple shear: the exact steady state (:ref:`physics-homogeneous-shear`).

With uniform :math:`\nu` and shear rate, the energy balance
:math:`\mu_{kc}\dot\gamma^2 = \gamma` gives
:math:`T/(d\dot\gamma)^2 = F_\mu/F_\gamma`, Bagnold stresses
:math:`\tau, p \propto \rho_s d^2 \dot\gamma^2`, plus the rate-independent
frictional part :math:`p_f \sin\varphi` and :math:`p_f`.
For mu(I), the dilatancy law gives :math:`I` from the fill.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

from .._checks import check_positive, check_range, check_scalar
from ..models import Model


@dataclass(frozen=True)
class SimpleShear:
    """Scene: uniform shear of a granular material at fill ``nu``."""

    model: Model
    nu: float
    shear_rate: float
    diameter: float
    density: float

    def __post_init__(self):
        if not isinstance(self.model, Model):
            msg = f"model must be a granpde Model (see granpde.models), got {self.model!r}"
            raise ValueError(msg)
        if self.model.family == "nonlocal":
            msg = ("homogeneous simple shear of the nonlocal model is its local law "
                   "mu = mu_s + b I at any pressure: a fill does not fix it (use mu_i)")
            raise ValueError(msg)
        # the fill is called "fill" in messages, as in scene files and results
        for name, label in (("nu", "fill"), ("shear_rate", "shear_rate"),
                            ("diameter", "diameter"), ("density", "density")):
            object.__setattr__(self, name, check_scalar(label, getattr(self, name)))
        self.model.check_nu(self.nu, "fill")
        if self.model.family == "mu_i":
            check_range("fill", self.nu, 0.0, self.model.nu_max, low_open=True, high_open=True)
        check_positive("shear_rate", self.shear_rate)
        check_positive("diameter", self.diameter)
        check_positive("density", self.density)
        if self.model.is_kinetic and self.model.restitution >= 1.0:
            msg = (
                "restitution must be < 1 for a steady homogeneous shear: elastic grains "
                "have no dissipation to balance the shear heating"
            )
            raise ValueError(msg)
        if self.model.is_kinetic and self.nu <= 0:
            msg = "fill must be > 0 for homogeneous shear of a kinetic model"
            raise ValueError(msg)

    def describe(self) -> dict:
        return {
            "kind": "simple_shear",
            "fill": self.nu,
            "shear_rate": self.shear_rate,
            "diameter": self.diameter,
            "density": self.density,
            "model": self.model.describe(),
        }


@dataclass(frozen=True)
class SimpleShearResult:
    """Exact homogeneous steady state (SI units; scaled values are dimensionless)."""

    temperature: float | None  # m^2/s^2; None for mu(I)
    shear_stress: float  # Pa
    pressure: float  # Pa
    mu_eff: float
    inertial_number: float
    temperature_scaled: float | None  # T / (d gamma_dot)^2
    shear_stress_scaled: float  # tau / (rho_s d^2 gamma_dot^2)
    pressure_scaled: float  # p / (rho_s d^2 gamma_dot^2)
    frictional_pressure: float  # Pa
    crossover_shear_rate: float | None  # 1/s, friction only

    def as_dict(self) -> dict:
        return asdict(self)


def _check_finite(scene: SimpleShear, *values: float) -> None:
    if not all(0.0 < v < math.inf for v in values):
        msg = (
            f"shear_rate={scene.shear_rate:g}, diameter={scene.diameter:g}, "
            f"density={scene.density:g} and fill={scene.nu:g} give a stress or "
            "temperature outside the floating-point range"
        )
        raise ValueError(msg)


def solve_simple_shear(scene: SimpleShear) -> SimpleShearResult:
    """The exact steady state of a :class:`SimpleShear` scene.

    Raises:
        ValueError: if ``scene`` is not a :class:`SimpleShear`, or if the inputs
            put a stress or the temperature outside the floating-point range.
    """
    if not isinstance(scene, SimpleShear):
        msg = f"scene must be a SimpleShear, got {scene!r}"
        raise ValueError(msg)
    m, rate, d, rho = scene.model, scene.shear_rate, scene.diameter, scene.density
    bagnold = rho * d * d * rate * rate
    if not 0.0 < bagnold < math.inf:
        msg = (
            f"density * diameter^2 * shear_rate^2 = {bagnold:g} Pa is outside the "
            f"floating-point range (density={rho:g}, diameter={d:g}, shear_rate={rate:g})"
        )
        raise ValueError(msg)
    if m.family == "mu_i":
        inertial = (m.nu_max - scene.nu) / m.dilatancy
        ch = m.choices["mu_i"]
        mu = ch.closure.func(inertial, ch.array)
        p = bagnold / (inertial * inertial)
        _check_finite(scene, mu * p, p)
        return SimpleShearResult(None, mu * p, p, mu, inertial, None, mu * p / bagnold,
                                 p / bagnold, 0.0, None)
    c = {k: float(v) for k, v in m.coefficients(scene.nu).items()}
    if not (c["F_gamma"] > 0.0 and all(math.isfinite(v) for v in c.values())):
        msg = (
            f"fill={scene.nu:g} gives dimensionless coefficients outside the floating-point "
            f"range (F_mu={c['F_mu']:g}, F_gamma={c['F_gamma']:g}, F_p={c['F_p']:g})"
        )
        raise ValueError(msg)
    t_scaled = c["F_mu"] / c["F_gamma"]
    tau_scaled = c["F_mu"] * math.sqrt(t_scaled)
    p_scaled = c["F_p"] * c["F_mu"] / c["F_gamma"]
    p_f = c["p_f"]
    tau_f, crossover = 0.0, None
    if m.has_friction:
        ch = m.choices["frictional_viscosity"]
        tau_f = ch.closure.func(p_f, rate, ch.array) * rate
        # the Coulomb stress p_f sin(phi); a closure without "phi" gives its own stress
        params = ch.closure.params
        coulomb = p_f * math.sin(ch.par[params.index("phi")]) if "phi" in params else tau_f
        crossover = math.sqrt(coulomb / (rho * d * d * tau_scaled)) if coulomb > 0 else 0.0
    tau = bagnold * tau_scaled + tau_f
    p = bagnold * p_scaled + p_f
    temperature = t_scaled * (d * rate) * (d * rate)
    _check_finite(scene, tau, p, temperature)
    inertial = rate * d / math.sqrt(p / rho)
    return SimpleShearResult(
        temperature=temperature,
        shear_stress=tau,
        pressure=p,
        mu_eff=tau / p,
        inertial_number=inertial,
        temperature_scaled=t_scaled,
        shear_stress_scaled=tau / bagnold,
        pressure_scaled=p / bagnold,
        frictional_pressure=p_f,
        crossover_shear_rate=crossover,
    )


def dense_limit_exponents(beta: float) -> dict[str, float]:
    r"""Exponents of :math:`\epsilon = \nu_c - \nu` in homogeneous shear
    (:ref:`physics-homogeneous-shear`).

    For a viscosity diverging as :math:`\epsilon^{-\beta}` and simple-pole
    pressure, conductivity and dissipation.

    Raises:
        ValueError: if ``beta`` is not a finite number >= 1.
    """
    beta = check_scalar("beta", beta)
    if beta < 1.0:
        msg = f"beta must be >= 1 (Enskog is beta = 1), got {beta}"
        raise ValueError(msg)
    return {
        "temperature_scaled": 1.0 - beta,
        "pressure_scaled": -beta,
        "shear_stress_scaled": -(3.0 * beta - 1.0) / 2.0,
        "mu_eff": -(beta - 1.0) / 2.0,
    }


def dilute_temperature_limit(restitution: float) -> float:
    r"""Lun's dilute limit of :math:`T\nu^2/(d\dot\gamma)^2`, :ref:`physics-homogeneous-shear`.

    Raises:
        ValueError: if ``restitution`` is not in (0, 1): elastic grains (e = 1)
            have no steady homogeneous shear.
    """
    restitution = check_scalar("restitution", restitution)
    check_range("restitution", restitution, 0.0, 1.0, low_open=True, high_open=True)
    eta = 0.5 * (1.0 + restitution)
    return 5.0 * math.pi / (4608.0 * eta**2 * (2.0 - eta) * (1.0 - eta))
