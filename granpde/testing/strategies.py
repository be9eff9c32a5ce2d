"""Hypothesis strategies for physically valid granpde inputs.

The bounds come from the validity data of the closures
(:attr:`Closure.nu_range <granpde.closures.Closure.nu_range>`) and from the
packing limit of a model (:attr:`Model.nu_max <granpde.models.Model.nu_max>`),
so documentation, runtime checks and tests cannot drift apart. Dimensional
quantities are drawn log-uniformly.

This module needs hypothesis (the ``test`` extra); nothing else in granpde
imports it. Example::

    from hypothesis import given
    from hypothesis import strategies as st
    from granpde.testing import strategies as gst

    @given(model=gst.models("ktgf", restitution=st.sampled_from([0.7, 0.9])), data=st.data())
    def test_pressure_positive(model, data):
        nu = data.draw(gst.volume_fractions(model))
        assert model.coefficients(nu)["F_p"] > 0
"""

from __future__ import annotations

import functools
import math

from hypothesis import strategies as st

from ..closures import BOCQUET_2001, REGISTRIES, Closure
from ..models import FACTORIES, NU_MAX_BOUND, Model, build
from ..scenes.simple_shear import SimpleShear

__all__ = [
    "cached_model",
    "closure_names",
    "closures",
    "densities",
    "diameters",
    "friction_angles",
    "inertial_numbers",
    "log_uniform",
    "model_options",
    "models",
    "nu_bounds",
    "packing_limits",
    "restitutions",
    "shear_rates",
    "simple_shear_scenes",
    "temperatures",
    "volume_fractions",
]

#: roles whose closures are functions of the volume fraction
_NU_ROLES = (
    "radial",
    "pressure",
    "viscosity",
    "conductivity",
    "dissipation",
    "frictional_pressure",
)
_DIVERGENCE_FORMS = ("B1", "B2", "B3")


def log_uniform(min_value: float, max_value: float) -> st.SearchStrategy[float]:
    """Floats in [min_value, max_value] (both > 0), uniform in the logarithm."""
    if not 0.0 < min_value <= max_value < math.inf:
        msg = f"need 0 < min_value <= max_value < inf, got {min_value}, {max_value}"
        raise ValueError(msg)
    low, high = math.log(min_value), math.log(max_value)
    return st.floats(low, high).map(lambda x: min(max(math.exp(x), min_value), max_value))


def restitutions(*, elastic: bool = True, min_value: float = 0.0) -> st.SearchStrategy[float]:
    """Restitution coefficients in (min_value, 1] (``elastic=False``: (min_value, 1))."""
    return st.floats(min_value, 1.0, exclude_min=True, exclude_max=not elastic)


def packing_limits(
    min_value: float = 0.55, max_value: float = NU_MAX_BOUND
) -> st.SearchStrategy[float]:
    """Packing limits nu_max [-]; the default keeps the friction onset 0.5 below them."""
    return st.floats(min_value, min(max_value, NU_MAX_BOUND))


def diameters(min_value: float = 1e-5, max_value: float = 1e-1) -> st.SearchStrategy[float]:
    """Particle diameters d [m], log-uniform (10 um to 10 cm by default)."""
    return log_uniform(min_value, max_value)


def densities(min_value: float = 1e2, max_value: float = 2e4) -> st.SearchStrategy[float]:
    """Particle densities rho_s [kg m^-3], log-uniform."""
    return log_uniform(min_value, max_value)


def shear_rates(min_value: float = 1e-3, max_value: float = 1e4) -> st.SearchStrategy[float]:
    """Shear rates [1/s], log-uniform."""
    return log_uniform(min_value, max_value)


def temperatures(min_value: float = 1e-10, max_value: float = 1e2) -> st.SearchStrategy[float]:
    """Granular temperatures T [m^2 s^-2], log-uniform (OpenFOAM bounds T <= 100)."""
    return log_uniform(min_value, max_value)


def inertial_numbers(min_value: float = 1e-6, max_value: float = 1.0) -> st.SearchStrategy[float]:
    """Inertial numbers I [-], log-uniform."""
    return log_uniform(min_value, max_value)


def friction_angles(min_value: float = 10.0, max_value: float = 45.0) -> st.SearchStrategy[float]:
    """Internal friction angles [deg] (the model interface takes degrees)."""
    return st.floats(min_value, max_value)


def nu_bounds(source: Closure | Model | None = None, nu_max: float | None = None):
    """Validity interval ``(low, high)`` of the volume fraction.

    Args:
        source: a closure (its ``nu_range`` below ``nu_max``), a model (the
            intersection over its closures, below ``model.nu_max``) or None.
        nu_max: packing limit; defaults to the model's, else 0.63.

    Returns:
        ``(low, high)``; valid volume fractions lie in [low, high).
    """
    if isinstance(source, Model):
        nu_max = source.nu_max if nu_max is None else nu_max
        cls = [source.choices[r].closure for r in _NU_ROLES if r in source.choices]
    else:
        nu_max = 0.63 if nu_max is None else nu_max
        cls = [] if source is None else [source]
    low = max([0.0, *(c.nu_range[0] for c in cls)])
    high = min([nu_max, *(c.nu_upper(nu_max) for c in cls)])
    return low, high


def volume_fractions(
    source: Closure | Model | None = None,
    *,
    nu_max: float | None = None,
    min_value: float | None = None,
    max_value: float | None = None,
    min_gap: float = 0.0,
) -> st.SearchStrategy[float]:
    """Volume fractions nu strictly inside the validity interval of ``source``.

    Args:
        source: closure or model whose validity data bound the draw (see
            :func:`nu_bounds`).
        nu_max: packing limit for a closure or for no source.
        min_value: raise the lower bound (e.g. to stay off the dilute limit).
        max_value: lower the upper bound.
        min_gap: keep at least this distance below the upper bound (the pole of
            g0 sits there for packing-limited closures).
    """
    low, high = nu_bounds(source, nu_max)
    if min_value is not None:
        low = max(low, min_value)
    high = high - min_gap
    if max_value is not None:
        high = min(high, max_value)
    if not low < high:
        msg = f"empty volume-fraction interval ({low}, {high})"
        raise ValueError(msg)
    return st.floats(low, high, exclude_min=True, exclude_max=True, allow_subnormal=False)


def closure_names(family: str) -> st.SearchStrategy[str]:
    """Registered closure names of a family."""
    try:
        registry = REGISTRIES[family]
    except KeyError:
        msg = f"unknown closure family {family!r}; known: {', '.join(REGISTRIES)}"
        raise ValueError(msg) from None
    return st.sampled_from(registry.names())


def closures(family: str) -> st.SearchStrategy[Closure]:
    """Registered closures of a family."""
    return closure_names(family).map(REGISTRIES[family].get)


def _kinetic_viscosities() -> list[str]:
    reg = REGISTRIES["viscosity"]
    return [n for n in reg.names() if reg.get(n).reference != BOCQUET_2001]


def _names(role: str) -> st.SearchStrategy[str]:
    if role == "viscosity":
        return st.sampled_from(_kinetic_viscosities())
    return closure_names(role)


def model_options(family: str, **fixed) -> st.SearchStrategy[dict]:
    """Factory options of a model family: combinations of registered closure names.

    Args:
        family: ``"ktgf"``, ``"ktgf_friction"``, ``"divergence"``, ``"mu_i"`` or
            ``"nonlocal"``.
        **fixed: options to fix; a value, or a strategy to draw it from.
            ``restitution`` defaults to :func:`restitutions`; ``nu_max`` to the
            factory default.

    Returns:
        Keyword dictionaries for :func:`granpde.models.build`.
    """
    if family not in FACTORIES:
        msg = f"unknown model family {family!r}; known: {', '.join(FACTORIES)}"
        raise ValueError(msg)
    drawn: dict[str, st.SearchStrategy] = {"restitution": restitutions()}
    if family == "mu_i":
        drawn["rheology"] = closure_names("mu_i")
    elif family == "nonlocal":
        drawn["rheology"] = closure_names("nonlocal_fluidity")
        drawn["A"] = st.floats(0.05, 1.5)
    else:
        roles = ["radial", "pressure", "conductivity", "dissipation"]
        if family == "divergence":
            drawn["form"] = st.sampled_from(_DIVERGENCE_FORMS)
        else:
            roles.append("viscosity")
        if family == "ktgf_friction":
            drawn["friction_angle_deg"] = friction_angles()
        drawn.update({role: _names(role) for role in roles})
    for key, value in fixed.items():
        drawn[key] = value if isinstance(value, st.SearchStrategy) else st.just(value)
    return st.fixed_dictionaries(drawn)


#: the families whose options :func:`model_options` draws (the kinetic closures or mu(I))
_DRAWN = ("divergence", "ktgf", "ktgf_friction", "mu_i")


@functools.lru_cache(maxsize=256)
def _cached(family: str, items: tuple) -> Model:
    return build(family, **dict(items))


def cached_model(family: str, **options) -> Model:
    """Build a model once per distinct options (compiling its kernel is the slow part).

    Options must be hashable (names, numbers or closures).
    """
    return _cached(family, tuple(sorted(options.items())))


def models(family: str | None = None, **fixed) -> st.SearchStrategy[Model]:
    """Models of a family (any family if None), built through :func:`cached_model`.

    Each distinct model compiles a kernel (about 0.3 s), so pass a small
    ``sampled_from`` for ``restitution`` when many examples are drawn.
    """
    families = sorted(_DRAWN) if family is None else [family]
    return st.sampled_from(families).flatmap(
        lambda fam: model_options(fam, **fixed).map(lambda o: cached_model(fam, **o))
    )


@st.composite
def simple_shear_scenes(
    draw, model: Model | st.SearchStrategy[Model] | None = None, *, min_fill: float = 1e-6
):
    """Valid homogeneous-shear scenes: fill inside the model's validity.

    Args:
        model: a model with restitution < 1, a strategy of such models, or None
            (a KTGF model with e < 1).
        min_fill: smallest fill; far below it the dissipation (~ nu^2)
            underflows.
    """
    if model is None:
        model = models("ktgf", restitution=restitutions(elastic=False))
    m = draw(model) if isinstance(model, st.SearchStrategy) else model
    fill = draw(volume_fractions(m, min_value=min_fill))
    return SimpleShear(m, fill, draw(shear_rates()), draw(diameters()), draw(densities()))
