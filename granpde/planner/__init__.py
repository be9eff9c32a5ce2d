"""Planned solves: the physics and the discretisation a scene needs for a tolerance.

``granpde.plan(scene, rtol=1e-4)`` returns a :class:`~.planning.Plan`, every choice with the
dimensionless number that justified it; ``Plan.solve()`` runs it and proves it, returning
a :class:`~.solve.PlannedSolution` whose error estimate bounds both the inner-wall stress
error and the profile error (:mod:`.errors`), or says why it cannot::

    import granpde
    planned = granpde.plan(scene, rtol=1e-4).solve()
    print(planned.explain())
    planned.solution.shear_stress_inner, planned.error, planned.met

Modules: :mod:`.groups` (the physics criteria), :mod:`.errors` (what error means, its
estimate), :mod:`.discretisation` (the a priori error model and the choice),
:mod:`.cost` (the measured cost model), :mod:`.planning`, :mod:`.ladder` (the solves),
:mod:`.proof` (the full model at a reduced solution), :mod:`.solve` (running a plan),
:mod:`.report` (``--explain``).
"""

import importlib

#: names loaded on first use (the scene-file schema reads :data:`.errors.RTOL_RANGE`
#: without loading the solvers)
_WHERE = {"Plan": "planning", "plan": "planning", "PlannedSolution": "solve", "execute": "solve"}

__all__ = sorted(_WHERE)


def __getattr__(name: str):
    if name in _WHERE:
        return getattr(importlib.import_module(f".{_WHERE[name]}", __name__), name)
    msg = f"module {__name__!r} has no attribute {name!r}"
    raise AttributeError(msg)


def __dir__():
    return __all__
