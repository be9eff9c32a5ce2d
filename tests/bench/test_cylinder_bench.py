"""The (r, z) benchmark's py-pde runs leave no alarm behind."""

from __future__ import annotations

import signal

from granpde.bench import cylinder


def test_a_capped_pypde_run_disarms_its_backstop():
    """Regression: the run armed a SIGALRM backstop without a handler and never disarmed
    it, so the benchmark process was killed (exit 142) seconds after a quick run."""
    before = signal.getsignal(signal.SIGALRM)
    out = cylinder._pypde_run(cylinder.scene("newtonian", 8), tol=1e-12, cap=0.05)
    assert out["reason"]  # steady, capped or failed: a result either way
    assert signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0)
    assert signal.getsignal(signal.SIGALRM) is before
