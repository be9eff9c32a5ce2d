"""Hypothesis strategies of valid Couette scene files: the benchmark's generator
(:mod:`granpde.bench.valid_scenes`) driven by hypothesis's draws, so the property tests
and the fixed-seed sample draw from one definition of the valid space."""

from __future__ import annotations

import math
from collections.abc import Sequence

from hypothesis import strategies as st

from granpde.bench import valid_scenes


class HypothesisDraws:
    """The random choices of :func:`granpde.bench.valid_scenes.scene_data` from a
    hypothesis ``draw`` (weights are ignored: hypothesis explores every choice)."""

    def __init__(self, draw):
        self.draw = draw

    def uniform(self, low: float, high: float) -> float:
        return self.draw(st.floats(low, high, allow_nan=False))

    def log_uniform(self, low: float, high: float) -> float:
        x = self.draw(st.floats(math.log(low), math.log(high)))
        return min(max(math.exp(x), low), high)

    def choice(self, options: Sequence, weights: Sequence[float] | None = None):
        return self.draw(st.sampled_from(options))

    def chance(self, p: float) -> bool:
        return self.draw(st.booleans())


@st.composite
def couette_scene_files(draw, cells: tuple[int, ...] = valid_scenes.CELLS):
    """Valid Couette scene files (the nested tables of a TOML file) over the documented
    space, on grids of ``cells``."""
    return valid_scenes.scene_data(HypothesisDraws(draw), cells)
