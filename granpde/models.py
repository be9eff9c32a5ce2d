"""Layer 1.5: named, immutable bundles of closures and parameters.

Build a model in one line and vary it::

    >>> from granpde import models
    >>> m = models.divergence(beta=2.0)
    >>> m.vary(restitution=0.8).restitution
    0.8

Every closure is chosen by registry name, by a :class:`~granpde.closures.Closure`
or by a plain function with the family's signature; closure parameters are
passed as keywords and routed to the closure that declares them.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np
from numba import njit

from ._checks import check_positive, check_range, check_scalar
from .closures import REGISTRIES, Closure, custom_closure
from .closures.nonlocal_fluidity import (
    MODEL_PARAMETERS,
    PACKING_FRACTION,
    check_model_parameters,
)
from .closures.runtime import slot_addresses
from .core import local, pack_model

#: the granular families (:data:`FACTORIES` adds the newtonian verification fluid)
FAMILIES = ("ktgf", "ktgf_friction", "divergence", "mu_i", "nonlocal")
#: the families with a granular temperature (kinetic-theory coefficients)
KINETIC_FAMILIES = ("ktgf", "ktgf_friction", "divergence")
_KINETIC_ROLES = ("radial", "pressure", "viscosity", "conductivity", "dissipation")
_FRICTION_ROLES = ("frictional_pressure", "frictional_viscosity")
#: packing limit of spheres cannot exceed the FCC value
NU_MAX_BOUND = math.pi / (3.0 * math.sqrt(2.0))


@dataclass(frozen=True)
class Choice:
    """A closure with its parameter values."""

    closure: Closure
    par: tuple[float, ...]

    @cached_property
    def array(self) -> np.ndarray:
        return np.array(self.par, dtype=np.float64)

    def describe(self) -> dict:
        return {"name": self.closure.name, **dict(zip(self.closure.params, self.par, strict=True))}


@dataclass(frozen=True)
class Model:
    """A closure family with all choices resolved (see the factory functions)."""

    family: str
    restitution: float
    nu_max: float
    choices: dict[str, Choice]
    options: dict = field(default_factory=dict)
    dilatancy: float = 0.0
    #: the constant viscosity of the ``newtonian`` family [Pa s] (0 for the others)
    viscosity: float = 0.0

    def __post_init__(self):
        # the dicts are private copies; freeze them against mutation by users
        object.__setattr__(self, "choices", dict(self.choices))
        object.__setattr__(self, "options", dict(self.options))

    def __getitem__(self, role: str) -> Choice:
        return self.choices[role]

    @property
    def is_kinetic(self) -> bool:
        """True for models that carry a granular temperature."""
        return "viscosity" in self.choices

    @property
    def has_friction(self) -> bool:
        fp = self.choices.get("frictional_pressure")
        return fp is not None and fp.closure.name != "none"

    @property
    def friction_angle_deg(self) -> float:
        """Internal friction angle [deg] (stored in radians in the closure parameters)."""
        choice = self.choices.get("frictional_viscosity")
        if choice is None or "phi" not in choice.closure.params:
            msg = f"the {self.family} model has no friction angle"
            raise ValueError(msg)
        return math.degrees(choice.par[choice.closure.params.index("phi")])

    def vary(self, **changes) -> Model:
        """A new model of the same family with some options changed."""
        return FACTORIES[self.family](**{**self.options, **changes})

    def describe(self) -> dict:
        """Plain-data description (for JSON output)."""
        out = {"family": self.family, "restitution": self.restitution, "nu_max": self.nu_max}
        out.update({role: c.describe() for role, c in self.choices.items()})
        if self.family == "mu_i":
            out["dilatancy"] = self.dilatancy
        if self.family == "newtonian":
            out["viscosity"] = self.viscosity
        if self.family == "nonlocal":
            out["packing_fraction"] = out.pop("nu_max")
        return out

    def check_nu(self, nu, name: str = "nu"):
        return check_range(name, nu, 0.0, self.nu_max, high_open=True)

    @cached_property
    def runtime(self) -> tuple[np.ndarray, tuple]:
        """What kernels receive of this model: its vector of codes and parameters
        (:func:`granpde.core.pack_model`) and the closure-function slots
        (:func:`granpde.closures.runtime.slot_addresses`, compiled adapters of the
        user's own closures). Compiled code never depends on either."""
        closures = {role: (c.closure.code, c.par) for role, c in self.choices.items()}
        vector = pack_model(self.restitution, self.nu_max, closures,
                            frictional_heating=self.options.get("frictional_heating", False))
        return vector, slot_addresses({role: c.closure for role, c in self.choices.items()})

    def coefficients(self, nu) -> dict[str, np.ndarray]:
        """Dimensionless coefficients and p_f at volume fractions ``nu`` (validated)."""
        if not self.is_kinetic:
            msg = f"the {self.family} model has no kinetic-theory coefficients"
            raise ValueError(msg)
        nu = self.check_nu(nu)
        flat = np.atleast_1d(nu).astype(float).ravel()
        out = np.empty((6, flat.size))
        _coefficients(*self.runtime, flat, out)
        keys = ("g0", "F_p", "F_mu", "F_kappa", "F_gamma", "p_f")
        return {k: out[i].reshape(np.shape(nu)) for i, k in enumerate(keys)}

    def transport(self, nu, temperature, *, diameter, density) -> dict[str, np.ndarray]:
        """Dimensional coefficients at volume fraction ``nu`` and temperature (validated).

        Args:
            nu: volume fraction [-], in [0, nu_max).
            temperature: granular temperature T [m^2 s^-2], > 0.
            diameter: particle diameter d [m], > 0.
            density: particle density rho_s [kg m^-3], > 0.

        Returns:
            ``pressure`` (kinetic-collisional, rho_s T F_p) [Pa], ``viscosity``
            (rho_s d sqrt(T) F_mu) [Pa s], ``conductivity`` (rho_s d sqrt(T)
            F_kappa) [kg m^-1 s^-1], ``dissipation`` (rho_s T^1.5 F_gamma / d)
            [W m^-3] and ``frictional_pressure`` [Pa], broadcast over the inputs.
        """
        nu = self.check_nu(nu)
        temperature = check_positive("temperature", temperature)
        d = check_positive("diameter", diameter)
        rho = check_positive("density", density)
        shape = np.broadcast_shapes(nu.shape, temperature.shape, d.shape, rho.shape)
        c = self.coefficients(np.broadcast_to(nu, shape))
        sqrt_t = np.sqrt(temperature)
        return {
            "pressure": rho * temperature * c["F_p"],
            "viscosity": rho * d * sqrt_t * c["F_mu"],
            "conductivity": rho * d * sqrt_t * c["F_kappa"],
            "dissipation": rho * temperature * sqrt_t * c["F_gamma"] / d,
            "frictional_pressure": c["p_f"],
        }


@njit(cache=True)
def _coefficients(model, fns, nus, out):
    nu_max = model[1]
    for i in range(nus.size):
        out[:, i] = local(model, fns, nus[i], nu_max - nus[i])


def _resolve(role: str, spec) -> Closure:
    registry = REGISTRIES[role]
    if isinstance(spec, str | Closure):
        return registry.get(spec)
    if callable(spec):
        return custom_closure(role, spec)
    msg = f"{role} must be a closure name, a Closure or a function, got {spec!r}"
    raise ValueError(msg)


def _build(family, restitution, nu_max, specs, params, options, *, fixed=None, dilatancy=0.0):
    """Resolve closures, route keyword parameters, validate, return a Model."""
    restitution = check_scalar("restitution", restitution)
    check_range("restitution", restitution, 0.0, 1.0, low_open=True)
    nu_max = check_scalar("nu_max", nu_max)
    check_range("nu_max", nu_max, 0.0, NU_MAX_BOUND, low_open=True)
    closures = {role: _resolve(role, spec) for role, spec in specs.items()}
    values = {role: {} for role in closures}
    for role, preset in (fixed or {}).items():
        if role in values:
            values[role].update({k: v for k, v in preset.items() if k in closures[role].params})
    internal = {(role, k) for role, preset in (fixed or {}).items() for k in preset}
    settable = {
        role: [p for p in cl.params if (role, p) not in internal] for role, cl in closures.items()
    }
    for key, value in params.items():
        owners = [role for role, names in settable.items() if key in names]
        if not owners:
            known = sorted({p for names in settable.values() for p in names})
            msg = (
                f"unknown model parameter {key!r} for the {family} model with these "
                f"closures; known: {', '.join(known) or 'none'}"
            )
            raise ValueError(msg)
        for role in owners:
            values[role][key] = check_scalar(key, value)
    choices = {}
    for role, cl in closures.items():
        par = cl.par(**values[role])
        choices[role] = Choice(cl, tuple(float(v) for v in par))
    _check_parameters(choices, nu_max)
    return Model(family, restitution, nu_max, choices, options, dilatancy)


def _check_parameters(choices: dict[str, Choice], nu_max: float) -> None:
    named = {
        (role, name): value
        for role, ch in choices.items()
        for name, value in zip(ch.closure.params, ch.par, strict=True)
    }
    for (role, name), value in named.items():
        if name in ("beta", "exponent", "n", "p") and value < (1.0 if name == "beta" else 0.0):
            low = 1 if name == "beta" else 0
            msg = f"{name} of the {role} closure must be >= {low}, got {value}"
            raise ValueError(msg)
        if name in ("fr", "coefficient", "c_eta", "g0_ref") and value <= 0:
            msg = f"{name} of the {role} closure must be > 0, got {value}"
            raise ValueError(msg)
        if name in ("nu_min", "nu_freeze"):
            check_range(name, value, 0.0, nu_max, high_open=True)
        if name in ("delta", "shear_rate_reg") and value < 0:
            msg = f"{name} of the {role} closure must be >= 0, got {value}"
            raise ValueError(msg)
        if name == "phi":
            check_range("friction_angle_deg", math.degrees(value), 0.0, 90.0, low_open=True,
                        high_open=True)


def _friction_params(friction_angle_deg, shear_rate_reg):
    angle = check_scalar("friction_angle_deg", friction_angle_deg)
    check_range("friction_angle_deg", angle, 0.0, 90.0, low_open=True, high_open=True)
    reg = check_scalar("shear_rate_reg", shear_rate_reg)
    if reg < 0:
        msg = f"shear_rate_reg must be >= 0 [1/s], got {reg}"
        raise ValueError(msg)
    return {"phi": math.radians(angle), "shear_rate_reg": reg}


def ktgf(
    *,
    restitution: float = 0.9,
    nu_max: float = 0.63,
    radial="sinclair_jackson",
    pressure="lun",
    viscosity="gidaspow",
    conductivity="gidaspow",
    dissipation="lun",
    **params: float,
) -> Model:
    """Model 1, pure KTGF: Lun pressure and dissipation, Gidaspow viscosity and conductivity."""
    options = dict(restitution=restitution, nu_max=nu_max, radial=radial, pressure=pressure,
                   viscosity=viscosity, conductivity=conductivity, dissipation=dissipation,
                   **params)
    specs = dict(radial=radial, pressure=pressure, viscosity=viscosity,
                 conductivity=conductivity, dissipation=dissipation,
                 frictional_pressure="none")
    fixed = {"viscosity": {"nu_c": nu_max}}
    return _build("ktgf", restitution, nu_max, specs, params, options, fixed=fixed)


def ktgf_friction(
    *,
    restitution: float = 0.9,
    nu_max: float = 0.63,
    radial="sinclair_jackson",
    pressure="lun",
    viscosity="gidaspow",
    conductivity="gidaspow",
    dissipation="lun",
    frictional_pressure="johnson_jackson",
    frictional_viscosity="schaeffer",
    friction_angle_deg: float = 28.5,
    shear_rate_reg: float = 1e-3,
    frictional_heating: bool = False,
    **params: float,
) -> Model:
    """Model 2: KTGF plus Johnson-Jackson frictional pressure and Schaeffer viscosity.

    Frictional work is not a source of granular temperature (as in MFiX and
    OpenFOAM); ``frictional_heating=True`` switches it into the energy source (a
    what-if, to see what that choice does). ``friction_angle_deg`` is in degrees;
    ``shear_rate_reg`` [1/s] regularises the Schaeffer viscosity (see
    :mod:`granpde.closures.friction`).
    """
    if not isinstance(frictional_heating, bool):
        msg = f"frictional_heating must be true or false, got {frictional_heating!r}"
        raise ValueError(msg)
    options = dict(restitution=restitution, nu_max=nu_max, radial=radial, pressure=pressure,
                   viscosity=viscosity, conductivity=conductivity, dissipation=dissipation,
                   frictional_pressure=frictional_pressure,
                   frictional_viscosity=frictional_viscosity,
                   friction_angle_deg=friction_angle_deg, shear_rate_reg=shear_rate_reg,
                   frictional_heating=frictional_heating, **params)
    specs = dict(radial=radial, pressure=pressure, viscosity=viscosity,
                 conductivity=conductivity, dissipation=dissipation,
                 frictional_pressure=frictional_pressure,
                 frictional_viscosity=frictional_viscosity)
    fixed = {
        "frictional_pressure": {"nu_max": nu_max},
        "frictional_viscosity": _friction_params(friction_angle_deg, shear_rate_reg),
        "viscosity": {"nu_c": nu_max},
    }
    return _build("ktgf_friction", restitution, nu_max, specs, params, options, fixed=fixed)


def divergence(
    *,
    restitution: float = 0.9,
    nu_max: float = 0.63,
    form: str = "B2",
    radial="sinclair_jackson",
    pressure="lun",
    conductivity="gidaspow",
    dissipation="lun",
    **params: float,
) -> Model:
    """Model 3, the viscosity-divergence model (Bocquet et al. 2001), no friction.

    ``form`` picks the divergent viscosity of :ref:`physics-divergence-forms`: ``"B1"``,
    ``"B2"`` (default: g0 -> g0^beta in the collisional viscosity) or ``"B3"``.
    """
    forms = {"B1": "bocquet_b1", "B2": "bocquet_b2", "B3": "bocquet_b3"}
    if form not in forms:
        msg = f"unknown divergence form {form!r}; known: {', '.join(forms)}"
        raise ValueError(msg)
    options = dict(restitution=restitution, nu_max=nu_max, form=form, radial=radial,
                   pressure=pressure, conductivity=conductivity, dissipation=dissipation,
                   **params)
    specs = dict(radial=radial, pressure=pressure, viscosity=forms[form],
                 conductivity=conductivity, dissipation=dissipation,
                 frictional_pressure="none")
    fixed = {"viscosity": {"nu_c": nu_max}}
    return _build("divergence", restitution, nu_max, specs, params, options, fixed=fixed)


def mu_i(
    *,
    nu_max: float = 0.63,
    rheology="jop_forterre_pouliquen",
    dilatancy: float = 0.2,
    restitution: float = 0.9,
    **params: float,
) -> Model:
    """Local mu(I) rheology with the dilatancy law nu = nu_max - dilatancy * I.

    ``dilatancy`` is a recollected order of magnitude (about 0.2 for glass
    beads [M]); vary it. ``restitution`` is carried for interface symmetry and
    unused by the rheology.
    """
    dil = check_scalar("dilatancy", dilatancy)
    if dil <= 0:
        msg = f"dilatancy must be > 0, got {dil}"
        raise ValueError(msg)
    options = dict(nu_max=nu_max, rheology=rheology, dilatancy=dilatancy,
                   restitution=restitution, **params)
    model = _build("mu_i", restitution, nu_max, {"mu_i": rheology}, params, options,
                   dilatancy=dil)
    _check_rheology(model)
    return model


def _check_rheology(model: Model) -> None:
    """A mu(I) law must start at mu(0) > 0 and rise with I (the Couette cell inverts it)."""
    choice = model.choices["mu_i"]
    inertial = np.concatenate([[0.0], np.geomspace(1e-6, 1e3, 40)])
    mu = np.array([choice.closure.func(i, choice.array) for i in inertial])
    if not (np.all(np.isfinite(mu)) and mu[0] > 0.0 and np.all(np.diff(mu) >= 0.0)
            and mu[-1] > mu[0]):
        msg = (f"the mu(I) rheology {choice.closure.name!r} must give mu(0) > 0 and rise with "
               f"I (mu_s < mu_2 for Jop's law); got mu(0) = {mu[0]:g}, mu(1e3) = {mu[-1]:g}")
        raise ValueError(msg)


def nonlocal_fluidity(*, rheology="henann_kamrin", packing_fraction: float = PACKING_FRACTION,
                      restitution: float = 0.9, **params: float) -> Model:
    """Nonlocal granular fluidity (Henann & Kamrin 2013), glass-bead mu_s, b, A by default.

    ``rheology`` is ``"henann_kamrin"`` (exact cooperativity length, written without its
    pole) or ``"henann_kamrin_capped"`` (the cap of Henann's UEL; parameter ``xi_cap``).
    ``packing_fraction`` is the uniform packing of the load (stored as ``nu_max``);
    ``restitution`` is carried for interface symmetry and unused.
    """
    phi = MODEL_PARAMETERS["packing_fraction"].check("packing_fraction", packing_fraction)
    options = dict(rheology=rheology, packing_fraction=packing_fraction,
                   restitution=restitution, **params)
    model = _build("nonlocal", restitution, phi, {"nonlocal_fluidity": rheology}, params,
                   options)
    choice = model.choices["nonlocal_fluidity"]
    check_model_parameters(choice.closure, choice.par, phi)
    return model


def newtonian(*, viscosity: float = 1.0, nu_max: float = 0.63,
              restitution: float = 0.9) -> Model:
    """A Newtonian fluid of constant ``viscosity`` [Pa s]: no closures, for verification
    against exact solutions of the (r, z) cells. ``nu_max`` is the solids fraction of
    its hydrostatic pressure (unless the scene gives one); ``restitution`` is carried
    for interface symmetry and unused."""
    eta = check_scalar("viscosity", viscosity)
    if eta <= 0:
        msg = f"viscosity must be > 0 [Pa s], got {eta}"
        raise ValueError(msg)
    options = dict(viscosity=viscosity, nu_max=nu_max, restitution=restitution)
    model = _build("newtonian", restitution, nu_max, {}, {}, options)
    return replace(model, viscosity=eta)


FACTORIES: dict[str, Callable[..., Model]] = {
    "ktgf": ktgf,
    "ktgf_friction": ktgf_friction,
    "divergence": divergence,
    "mu_i": mu_i,
    "newtonian": newtonian,
    "nonlocal": nonlocal_fluidity,
}


def build(family: str, **options) -> Model:
    """Build a model by family name (used by scene files)."""
    try:
        factory = FACTORIES[family]
    except KeyError:
        msg = f"unknown model family {family!r}; known: {', '.join(FACTORIES)}"
        raise ValueError(msg) from None
    try:
        return factory(**options)
    except TypeError as err:  # unexpected keyword from a scene file
        msg = f"bad option for the {family} model: {err}"
        raise ValueError(msg) from None
