"""Testing tools for granpde closures and models.

* :func:`check_closure` (also ``granpde.check_closure``) runs the limiting-case
  checks of a closure family on any closure, including a user's own function;
  it needs neither hypothesis nor pytest.
* :mod:`granpde.testing.strategies` holds the shared hypothesis strategies;
  it needs the ``test`` extra (hypothesis) and is not imported here.
"""

from .checks import CheckResult, ClosureCheckError, ClosureReport, check_closure

__all__ = ["CheckResult", "ClosureCheckError", "ClosureReport", "check_closure"]
