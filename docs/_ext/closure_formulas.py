"""The formula of every registered closure, written once as a sympy expression.

The physics reference shows each formula as LaTeX generated from the expression
here (:func:`latex`), and ``tests/test_docs.py`` evaluates the same expression
(:func:`evaluate`) against the compiled closure at sample points, so the page
cannot drift from the code. Write expressions in plain Python syntax with the
closure's argument and parameter names (see :data:`SYMBOLS`); ``where`` holds
auxiliary symbols, shown after the formula and substituted for evaluation.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cache

import sympy as sp
from sympy.parsing.sympy_parser import parse_expr

#: identifier in the expressions -> LaTeX
SYMBOLS = {
    "nu": r"\nu", "nu_max": r"\nu_{\max}", "e": "e", "g0": "g_0", "eta": r"\eta",
    "nu_freeze": r"\nu_f", "alpha": r"\alpha", "beta": r"\beta", "g0_ref": r"g_{0,\mathrm{ref}}",
    "c_eta": r"c_\eta", "nu_c": r"\nu_c", "fr": "F_r", "n": "n", "p": "p",
    "nu_min": r"\nu_{\min}", "delta": r"\delta", "coefficient": "A", "exponent": "b",
    "p_f": "p_f", "shear_rate": r"\dot\gamma", "phi": r"\varphi",
    "shear_rate_reg": r"\dot\gamma_{\mathrm{reg}}", "inertial": "I", "mu_s": r"\mu_s",
    "mu_2": r"\mu_2", "i_0": "I_0", "kappa_star": r"\kappa^*", "F_G": r"F_\mu^{\mathrm{G}}",
    "mu": r"\mu", "b": "b", "A": "A", "xi_cap": r"\xi_{\mathrm{cap}}", "delta_mu": r"\delta\mu",
    "a_cap": "a",
}
#: the left-hand side of each family's formula
LHS = {
    "radial": r"g_0(\nu)", "pressure": r"F_p", "viscosity": r"F_\mu",
    "conductivity": r"F_\kappa", "dissipation": r"F_\gamma", "bulk_viscosity": r"F_\lambda",
    "frictional_pressure": r"p_f(\nu)", "frictional_viscosity": r"\mu_f",
    "mu_i": r"\mu(I)",
    "nonlocal_fluidity": r"\left(G(\mu),\; m(\mu)\right)",
}
#: the arguments of each family's functions, in call order (before ``par``)
ARGUMENTS = {
    "radial": ("nu", "nu_max"), "pressure": ("nu", "e", "g0"), "viscosity": ("nu", "e", "g0"),
    "conductivity": ("nu", "e", "g0"), "dissipation": ("nu", "e", "g0"),
    "bulk_viscosity": ("nu", "e", "g0"), "frictional_pressure": ("nu",),
    "frictional_viscosity": ("p_f", "shear_rate"), "mu_i": ("inertial",),
    "nonlocal_fluidity": ("mu",),
}

_ETA = {"eta": "(1 + e)/2"}
_GIDASPOW_MU = ("4/5*nu**2*g0*(1 + e)/sqrt(pi)"
                " + 10*sqrt(pi)/(96*(1 + e)*g0)*(1 + 4/5*g0*nu*(1 + e))**2")
_CS = "(1 - nu/2)/(1 - nu)**3"


@dataclass(frozen=True)
class Formula:
    """A closure's formula: ``expr`` with the auxiliary definitions ``where``."""

    expr: str
    where: dict[str, str] = field(default_factory=dict)


FORMULAS = {
    ("radial", "carnahan_starling"): Formula(_CS),
    ("radial", "lun_savage"): Formula("(1 - nu/nu_max)**(-5*nu_max/2)"),
    ("radial", "sinclair_jackson"): Formula("(1 - (nu/nu_max)**Rational(1, 3))**(-1)"),
    ("radial", "ding_gidaspow"): Formula("3/(5*(1 - (nu/nu_max)**Rational(1, 3)))"),
    ("radial", "ma_ahmadi"): Formula(
        "(1 + 5/2*nu + 4.5904*nu**2 + 4.515439*nu**3)/(1 - (nu/nu_max)**3)**0.67802"),
    ("radial", "torquato"): Formula(
        "Piecewise((" + _CS + ", nu < nu_freeze), ((1 - nu_freeze/2)/(1 - nu_freeze)**3"
        "*(nu_max - nu_freeze)/(nu_max - nu), True))"),
    ("pressure", "lun"): Formula("nu*(1 + 2*(1 + e)*nu*g0)"),
    ("pressure", "syamlal_rogers_obrien"): Formula("2*(1 + e)*nu**2*g0"),
    ("viscosity", "gidaspow"): Formula(_GIDASPOW_MU),
    ("viscosity", "lun"): Formula(
        "5*sqrt(pi)*(2 + alpha)/288*((1 + 8/5*eta*nu*g0)*(1 + 8/5*eta*(3*eta - 2)*nu*g0)"
        "/(eta*(2 - eta)*g0) + 768/(25*pi)*eta*nu**2*g0)", _ETA),
    ("viscosity", "syamlal_obrien"): Formula(
        "4/5*nu**2*g0*(1 + e)/sqrt(pi)"
        " + nu*sqrt(pi)/(6*(3 - e))*(1 + 2/5*(1 + e)*(3*e - 1)*nu*g0)"),
    ("viscosity", "bocquet_b1"): Formula("F_G*Max(g0/g0_ref, 1)**(beta - 1)",
                                         {"F_G": _GIDASPOW_MU}),
    ("viscosity", "bocquet_b2"): Formula(
        "4/5*nu**2*g0**beta*(1 + e)/sqrt(pi)"
        " + 10*sqrt(pi)/(96*(1 + e)*g0)*(1 + 4/5*g0*nu*(1 + e))**2"),
    ("viscosity", "bocquet_b3"): Formula("c_eta*(1 - nu/nu_c)**(-beta)"),
    ("conductivity", "gidaspow"): Formula(
        "150*sqrt(pi)/(384*(1 + e)*g0)*(1 + 6/5*nu*g0*(1 + e))**2"
        " + 2*nu**2*g0*(1 + e)/sqrt(pi)"),
    ("conductivity", "lun"): Formula(
        "kappa_star/g0*((1 + 12/5*eta*nu*g0)*(1 + 12/5*eta**2*(4*eta - 3)*nu*g0)"
        " + 64/(25*pi)*(41 - 33*eta)*eta**2*nu**2*g0**2)",
        {"kappa_star": "75*sqrt(pi)/(48*eta*(41 - 33*eta))", **_ETA}),
    ("dissipation", "lun"): Formula("12*(1 - e**2)*nu**2*g0/sqrt(pi)"),
    ("bulk_viscosity", "bulk_lun"): Formula("4/3*nu**2*g0*(1 + e)/sqrt(pi)"),
    ("frictional_pressure", "johnson_jackson"): Formula(
        "Piecewise((0, nu <= nu_min), (fr*(nu - nu_min)**n/Max(nu_max - nu, delta)**p, True))"),
    ("frictional_pressure", "schaeffer"): Formula(
        "Piecewise((0, nu <= nu_min), (coefficient*(nu - nu_min)**exponent, True))"),
    ("frictional_pressure", "none"): Formula("0"),
    ("frictional_viscosity", "schaeffer"): Formula(
        "sin(phi)*p_f/sqrt(shear_rate**2 + shear_rate_reg**2)"),
    ("mu_i", "jop_forterre_pouliquen"): Formula(
        "mu_s + (mu_2 - mu_s)*inertial/(i_0 + inertial)"),
    ("nonlocal_fluidity", "henann_kamrin"): Formula(
        "(Piecewise(((1 - mu_s/mu)/b, mu > mu_s), (0, True)), Abs(mu - mu_s))"),
    ("nonlocal_fluidity", "henann_kamrin_capped"): Formula(
        "(Piecewise(((1 - mu_s/mu)/b, mu > mu_s), (0, True)),"
        " Piecewise(((A/(xi_cap - a_cap*(mu - mu_s)**2))**2, Abs(mu - mu_s) < delta_mu),"
        " (Abs(mu - mu_s), True)))",
        {"delta_mu": "(5*A/(4*xi_cap))**2", "a_cap": "A/(4*delta_mu**(5/2))"}),
}


def closure_label(family: str, name: str) -> str:
    """The Sphinx label of a closure's entry in the physics reference."""
    return f"closure-{family}-{name}".replace("_", "-")


def _local() -> dict:
    return {name: sp.Symbol(name) for name in SYMBOLS}


@cache
def _parsed(text: str, evaluate: bool):
    expr = parse_expr(text, local_dict=_local(), evaluate=evaluate)
    return sp.Tuple(*expr) if isinstance(expr, tuple) else expr


def _tex(text: str) -> str:
    names = {sp.Symbol(k): v for k, v in SYMBOLS.items()}
    return sp.latex(_parsed(text, False), order="none", symbol_names=names)


def latex(family: str, name: str) -> str:
    """The formula of a closure as LaTeX, ``lhs = rhs``, then its auxiliary symbols."""
    formula = FORMULAS[family, name]
    out = f"{LHS[family]} = {_tex(formula.expr)}"
    for symbol, text in formula.where.items():
        out += rf",\qquad {SYMBOLS[symbol]} = {_tex(text)}"
    return out


def evaluate(family: str, name: str, values: dict[str, float]) -> float:
    """The formula at ``values`` (arguments and parameters by name)."""
    formula = FORMULAS[family, name]
    expr = _parsed(formula.expr, True)
    for _ in range(3):  # auxiliary symbols may use each other
        expr = expr.subs({sp.Symbol(k): _parsed(v, True) for k, v in formula.where.items()})
    subs = {sp.Symbol(k): sp.Float(v, 30) for k, v in values.items()}
    value = expr.subs(subs)
    if isinstance(value, sp.Tuple):  # a family whose closures return a pair
        return tuple(float(v.evalf(30)) for v in value)
    return float(value.evalf(30))
