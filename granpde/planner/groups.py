r"""The dimensionless groups that decide which physics a Couette scene needs.

Each criterion reads the scene's data only (no solve) and returns a :class:`Decision`:
the choice, the group that justified it, its value and the threshold. A reduction is
proposed when its estimated relative effect on the answer is below
:data:`REDUCTION_SHARE` of the tolerance; every proposed reduction is proven after the
solve (:mod:`granpde.planner.proof`) and undone if the proof fails.

The groups use the homogeneous-shear state at the cell's reference fraction
:math:`\bar\nu` (the fill; for pressure confinement the dense-branch fraction at the
imposed pressure and the mean shear rate :math:`\bar{\dot\gamma} = \Delta V/W`), with the
model's dimensionless coefficients :math:`F_p, F_\mu, F_\kappa, F_\gamma`:

* **temperature**: the conduction length :math:`\ell = d\sqrt{2F_\kappa/F_\gamma}` against
  the length :math:`L_T` over which the local balance's temperature varies. With the
  pressure nearly uniform, the torque balance :math:`\tau\propto r^{-2}` moves the local
  stress ratio :math:`\mu_{eff}(\nu) = \sqrt{F_\mu F_\gamma}/F_p` by
  :math:`d\ln\tau/dr = -2/r`, so :math:`\nu` and with it :math:`T = p/(\rho_s F_p)` vary on
  :math:`L_T = r_i / (2A)`, :math:`A = |d\ln F_p/d\nu| / |d\ln\mu_{eff}/d\nu|`. Next to an
  adiabatic wall the conducting solution departs from the local balance by
  :math:`\Lambda_T = \ell/L_T` (relative, a wall layer of width :math:`\ell`), in the bulk
  by :math:`\Lambda_T^2`: the estimated effect is :math:`\Lambda_T` times
  :data:`TEMPERATURE_EFFECT`. The local balance
  exists only where :math:`\mu_{eff}` can follow the torque's :math:`(r_o/r_i)^2`:
  :math:`\delta\nu = 2\ln(r_o/r_i)/|d\ln\mu_{eff}/d\nu|` must stay within
  :data:`EXISTENCE_MARGIN` of the distance to the nearest bound (0 or nu_max). A wall that
  exchanges heat (fixed or Johnson-Jackson temperature) sets T over a conduction length
  next to it at O(1): conduction stays.
* **centrifugal term**: its pressure change across the gap against the pressure,
  :math:`\Pi_c = \rho_s\bar\nu V^2 W/(r_i\bar p)` (V the faster wall's speed,
  :math:`\bar p` the imposed pressure or the homogeneous-shear one at the fill): the
  estimated effect is :math:`\Pi_c` times :data:`CENTRIFUGAL_EFFECT`.
* **friction**: the frictional stress of the Johnson-Jackson and Schaeffer pressures is
  exactly zero below their onset fraction :math:`\nu_{min}`; the group is
  :math:`\bar\nu/\nu_{min}`, and the kinetic core (the same closures without friction) is
  tried when it is below 1. Whether nu stays below the onset *everywhere* is known only
  after the solve: the proof checks it exactly.
* **dimension**: a 1-D scene has nothing to reduce; an (r, z) cell uniform in z is planned
  as its radial cross-section (:mod:`granpde.planner.dimension`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from .. import models
from ..scenes.couette import Couette

#: a reduction is proposed when its estimated relative effect is below this share of rtol
REDUCTION_SHARE = 0.25
#: effect of the local balance per unit l/L_T: the largest change of T/max T it made on the
#: nearly planar divergence cells of the catalogue (10 d of 1 mm at r = 10 and 100 m,
#: 500 Pa) was 3.4 l/L_T, next to the walls
TEMPERATURE_EFFECT = 4.0
#: effect of the centrifugal term per unit Pi_c: 0.1-0.2 Pi_c on the centrifugal cells of
#: the catalogue (ktgf at 1e5 Pa and at a fill, divergence at a fill), the temperature
#: profile changing most
CENTRIFUGAL_EFFECT = 0.3
#: the local balance's fraction change across the gap must stay below this share of the
#: distance from the reference fraction to 0 or nu_max (its linearisation holds there)
EXISTENCE_MARGIN = 0.5
#: fractions of the homogeneous-shear table of pressure-confined cells
_TABLE = 400
#: relative step of the fraction derivatives
_STEP = 1e-4


@dataclass(frozen=True)
class Decision:
    """One choice of a plan and the number that justified it.

    Attributes:
        topic: ``"temperature"``, ``"centrifugal"``, ``"friction"``, ``"dimension"`` or
            ``"discretisation"``.
        choice: what the plan does (``"local balance"``, ``"dropped"``, ``"kinetic core"``,
            ``"order 6 on 64 cells"``, ...).
        group: the name of the number that decided it (``"l/L_T"``, ...).
        value: its value (NaN where no number applies).
        threshold: what the estimated effect was compared with (NaN where none).
        reason: one line a user can read.
        reduces: the choice removes physics from the scene's model.
    """

    topic: str
    choice: str
    group: str = ""
    value: float = float("nan")
    threshold: float = float("nan")
    reason: str = ""
    reduces: bool = False
    #: estimated relative effect of the reduction on the answer (NaN: none estimated)
    effect: float = float("nan")

    def as_dict(self) -> dict:
        def num(v):
            return None if v is None or math.isnan(v) else float(v)

        return {"topic": self.topic, "choice": self.choice, "group": self.group,
                "value": num(self.value), "threshold": num(self.threshold),
                "reason": self.reason, "reduces": self.reduces, "effect": num(self.effect)}


# -- the homogeneous-shear state ---------------------------------------------------------
def reference_fraction(scene: Couette) -> float:
    """The fill, or the dense-branch homogeneous-shear fraction at the imposed pressure and
    the mean shear rate (kept per scene: a plan asks for it several times)."""
    if scene.fill is not None:
        return float(scene.fill)
    return _kept_for(_FRACTIONS, scene, _fraction_at_pressure)


#: id(scene) -> (scene, its reference fraction); id(model) -> (model, its kinetic core)
_FRACTIONS: dict[int, tuple] = {}
_CORES: dict[int, tuple] = {}


def _kept_for(cache: dict, obj, compute):
    """``compute(obj)``, kept per immutable object (the object is held with its value, so
    its id stays its own; at most 32 kept)."""
    held = cache.get(id(obj))
    if held is None or held[0] is not obj:
        if len(cache) >= 32:
            cache.pop(next(iter(cache)))
        held = cache[id(obj)] = (obj, compute(obj))
    return held[1]


def _fraction_at_pressure(scene: Couette) -> float:
    m = scene.model
    nus = np.linspace(1e-3, m.nu_max * (1.0 - 1e-6), _TABLE)
    excess = homogeneous_pressure(scene, nus) - scene.pressure
    up = np.nonzero((excess[:-1] < 0) & (excess[1:] >= 0))[0]
    if not up.size:
        return float(nus[-1] if excess[-1] < 0 else nus[0])
    i = up[-1]
    return float(brentq(lambda nu: float(homogeneous_pressure(scene, nu)) - scene.pressure,
                        nus[i], nus[i + 1], xtol=1e-12, rtol=1e-12))


def homogeneous_pressure(scene: Couette, nu) -> np.ndarray:
    """Pressure of homogeneous shear at the mean shear rate and fractions ``nu`` [Pa]."""
    c = scene.model.coefficients(np.asarray(nu, dtype=float))
    rate = scene.speed_scale / scene.gap
    bagnold = scene.density * (scene.diameter * rate) ** 2
    return bagnold * c["F_mu"] * c["F_p"] / c["F_gamma"] + c["p_f"]


def shear_temperature(scene: Couette, nu: float) -> float:
    """T of homogeneous shear at the mean shear rate and ``nu``, d^2 gamma^2 F_mu / F_gamma
    [m^2/s^2] (generation = dissipation)."""
    c = scene.model.coefficients(min(nu, 0.999 * scene.model.nu_max))
    rate = scene.speed_scale / scene.gap
    return float((scene.diameter * rate) ** 2 * c["F_mu"] / c["F_gamma"])


def conduction_length(scene: Couette, nu: float) -> float:
    """d sqrt(2 F_kappa / F_gamma) at ``nu`` [m] (the decay length of sqrt(T) in the dense
    limit)."""
    c = scene.model.coefficients(min(nu, 0.999 * scene.model.nu_max))
    return float(scene.diameter * math.sqrt(2.0 * c["F_kappa"] / c["F_gamma"]))


def _log_slopes(model: models.Model, nu: float) -> tuple[float, float]:
    """d ln F_p / d nu and d ln mu_eff / d nu of the local balance at ``nu``."""
    step = _STEP * min(nu, model.nu_max - nu)
    c = model.coefficients(np.array([nu - step, nu + step]))
    f_p = np.log(c["F_p"])
    mu = np.log(np.sqrt(c["F_mu"] * c["F_gamma"]) / c["F_p"])
    return float((f_p[1] - f_p[0]) / (2 * step)), float((mu[1] - mu[0]) / (2 * step))


# -- the criteria --------------------------------------------------------------------------
def temperature(scene: Couette, rtol: float, nu: float) -> Decision:
    """Full conduction or the algebraic local balance (see the module docstring); ``nu``:
    the reference fraction."""
    topic = "temperature"
    if not scene.conduction:
        return Decision(topic, "local balance", reason="the scene asks for the local balance")
    hot = [side for side, w in (("inner", scene.inner), ("outer", scene.outer))
           if w.temperature != "adiabatic"]
    if hot:
        return Decision(topic, "conduction", reason=f"the {' and '.join(hot)} wall "
                        "exchanges heat: T differs at O(1) within a conduction length of it")
    m = scene.model
    ell = conduction_length(scene, nu)
    d_fp, d_mu = _log_slopes(m, nu)
    if d_mu == 0.0:
        return Decision(topic, "conduction", "dnu", math.inf, EXISTENCE_MARGIN,
                        "mu_eff(nu) is flat: the local balance cannot follow the torque")
    shift = 2.0 * math.log(scene.r_outer / scene.r_inner) / abs(d_mu)
    room = EXISTENCE_MARGIN * min(nu, m.nu_max - nu)
    if shift > room:
        return Decision(topic, "conduction", "dnu/room", shift / room, 1.0,
                        f"the local balance needs nu to change by {shift:.2g} across the gap "
                        f"(mu_eff(nu) must follow (r_o/r_i)^2), more than "
                        f"{EXISTENCE_MARGIN:g} of its room {min(nu, m.nu_max - nu):.2g}: "
                        "it has no steady state here")
    length = scene.r_inner / (2.0 * abs(d_fp / d_mu))
    group = ell / length
    effect = TEMPERATURE_EFFECT * group
    threshold = REDUCTION_SHARE * rtol
    what = (f"conduction length {ell:.3g} m against the {length:.3g} m over which the "
            "local balance varies")
    return Decision(topic, "local balance" if effect <= threshold else "conduction",
                    "l/L_T", group, threshold, what, effect <= threshold, effect)


def centrifugal(scene: Couette, rtol: float, nu: float) -> Decision:
    """Keep or drop the centrifugal term (see the module docstring)."""
    topic = "centrifugal"
    if not scene.centrifugal:
        return Decision(topic, "off", reason="the scene has no centrifugal term")
    pressure = scene.pressure if scene.pressure is not None else float(
        homogeneous_pressure(scene, nu))
    speed = max(abs(scene.wall_speed), abs(scene.outer_speed))
    group = scene.density * nu * speed**2 * scene.gap / (scene.r_inner * pressure)
    effect = CENTRIFUGAL_EFFECT * group
    threshold = REDUCTION_SHARE * rtol
    what = f"its pressure change across the gap against p = {pressure:.3g} Pa"
    return Decision(topic, "dropped" if effect <= threshold else "kept", "Pi_c", group,
                    threshold, what, effect <= threshold, effect)


def onset_fraction(model: models.Model) -> float | None:
    """The fraction below which the model's frictional stress is exactly zero (None where
    the frictional-pressure closure declares none)."""
    choice = model.choices.get("frictional_pressure")
    if choice is None or "nu_min" not in choice.closure.params:
        return None
    return float(choice.par[choice.closure.params.index("nu_min")])


def kinetic_core(model: models.Model) -> models.Model | None:
    """The model's kinetic closures without friction (``ktgf`` with the same choices), or
    None where they cannot be rebuilt without it. One core per model (models are
    immutable): a new model object packs its runtime vectors again (~1.5 ms)."""
    if not model.has_friction:
        return model
    return _kept_for(_CORES, model, _core)


def _core(model: models.Model) -> models.Model | None:
    friction = ("frictional_pressure", "frictional_viscosity")
    kinetic = [role for role in model.choices if role not in friction]
    shared = {p for role in kinetic for p in model.choices[role].closure.params}
    own = {p for role in friction for p in model.choices[role].closure.params} - shared
    keywords = {"frictional_pressure", "frictional_viscosity", "friction_angle_deg",
                "shear_rate_reg", "frictional_heating"}
    options = {k: v for k, v in model.options.items() if k not in keywords | own}
    try:
        core = models.ktgf(**options)
    except ValueError:
        return None
    same = all(core.choices.get(role) == model.choices[role] for role in kinetic)
    return core if same else None


def friction(scene: Couette, rtol: float, nu: float) -> Decision:
    """Keep the frictional stress or try the kinetic core (see the module docstring)."""
    topic = "friction"
    m = scene.model
    if not m.has_friction:
        return Decision(topic, "none", reason=f"the {m.family} model has no frictional stress")
    onset = onset_fraction(m)
    if onset is None or kinetic_core(m) is None:
        return Decision(topic, "kept", reason="the frictional closures declare no onset "
                        "fraction nu_min: no fraction is known to be friction-free")
    group = nu / onset
    what = f"reference fraction {nu:.3g} against the onset nu_min = {onset:g}"
    if group < 1.0:
        return Decision(topic, "kinetic core", "nu/nu_min", group, 1.0,
                        what + " (checked in every cell after the solve)", True, 0.0)
    return Decision(topic, "kept", "nu/nu_min", group, 1.0, what)


def dimension(scene: Couette, rtol: float) -> Decision:
    """The 1-D cell: axisymmetric and uniform in z by construction."""
    return Decision("dimension", "1-D", reason="the scene is axisymmetric and uniform "
                    "along the axis")


#: scene class -> its dimension rule (the (r, z) cells': :func:`granpde.planner.dimension.rule`,
#: which also returns the 1-D cell planned)
DIMENSION_RULES: dict[type, Callable[[object, float], Decision]] = {Couette: dimension}
#: the physics criteria of a Couette scene, ``(scene, rtol, reference fraction)``, in the
#: order a plan lists them
CRITERIA: tuple[Callable[[Couette, float, float], Decision], ...] = (temperature,
                                                                      centrifugal, friction)


def physics(scene: Couette, rtol: float) -> list[Decision]:
    """Every criterion's decision for ``scene`` at ``rtol``."""
    nu = reference_fraction(scene)
    return [criterion(scene, rtol, nu) for criterion in CRITERIA]


def reduce(scene: Couette, decision: Decision) -> Couette:
    """The scene with one reduction applied."""
    if decision.topic == "temperature":
        return scene.with_(conduction=False)
    if decision.topic == "centrifugal":
        return scene.with_(centrifugal=False)
    if decision.topic == "friction":
        return scene.with_(model=kinetic_core(scene.model))
    msg = f"no reduction for {decision.topic!r}"
    raise ValueError(msg)


def restore(scene: Couette, full: Couette, topic: str) -> Couette:
    """``scene`` with the physics of ``topic`` as in the full scene again."""
    if topic == "temperature":
        return scene.with_(conduction=full.conduction)
    if topic == "centrifugal":
        return scene.with_(centrifugal=full.centrifugal)
    if topic == "friction":
        return scene.with_(model=full.model)
    msg = f"no reduction for {topic!r}"
    raise ValueError(msg)
