"""The split-bottom benchmark's width exponent and table, on rows with known answers."""

from __future__ import annotations

import math

import pytest

from granpde.bench import split_bottom as bench


def _rows(alpha, fills=(0.01, 0.02, 0.03, 0.04), cut=()):
    keys = ("centre", "centre_error", "width_error", "rms", "width_in_diameters",
            "rate_change_x10", "rate_change_div10", "min_dissipation_centre",
            "recollected_centre", "torque_imbalance", "seconds")
    return [{"family": "nonlocal", "fill": h, "width": 0.003 * (h / 0.02) ** alpha,
             "clear": h not in cut, **dict.fromkeys(keys, 0.08)} for h in fills]


def test_width_exponent_of_a_power_law_leaving_out_cut_off_bands():
    rows = _rows(0.6)
    assert bench.width_exponent(rows) == pytest.approx(0.6, rel=1e-12)
    rows.append({**rows[-1], "fill": 0.05, "width": 1e-4, "clear": False})
    assert bench.width_exponent(rows) == pytest.approx(0.6, rel=1e-12)
    assert math.isnan(bench.width_exponent(_rows(0.6, cut=(0.01, 0.02, 0.03))))


def test_markdown_has_a_row_per_solve():
    rows = _rows(0.5)
    text = bench.markdown({"cells": [32, 16], "omega": bench.OMEGA, "rows": rows,
                           "width_exponent": {"nonlocal": bench.width_exponent(rows)}})
    assert text.count("| nonlocal |") == len(rows)
    assert "nonlocal 0.50" in text
