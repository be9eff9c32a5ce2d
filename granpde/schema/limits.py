"""Thresholds of the scene-file checks on SI magnitudes.

The scene classes refuse what no unit system makes sensible (their limits are constants of
:mod:`granpde.scenes.couette`); these catch a value given in the wrong unit, in a file
whose units are SI by definition. Each is stated with the reason for its value.
"""

from ..scenes.couette import MAX_CELLS

#: largest grain diameter [m] (cobbles): ``diameter = 1`` is a diameter in mm
MAX_DIAMETER = 0.1
#: smallest grain diameter [m]: finer powders are cohesive, outside these dry-grain models
MIN_DIAMETER = 1e-6
#: grain densities [kg/m^3]: from expanded polymer beads to beyond osmium (22 600);
#: ``density = 2.5`` is a density in g/cm^3
MIN_DENSITY, MAX_DENSITY = 10.0, 3e4
#: fastest wall in a file [m/s]: no granular shear flow is faster;
#: ``wall_speed = 1000`` is a speed in mm/s
MAX_FILE_SPEED = 100.0
#: a radius above this [m] with a gap above MM_GAP [m] reads as radii in millimetres
MM_RADIUS, MM_GAP = 10.0, 1.0
#: largest shear rate of homogeneous shear [1/s] (1 mm grains at 100 m/s relative speed)
MAX_SHEAR_RATE = 1e5
#: largest confining pressure [Pa]: grains crush far below 1 GPa
MAX_PRESSURE = 1e9
#: most cells of a fourth- or sixth-order solve: beyond it their discretisation error
#: (sixth order: ~4e-9 at 128 cells, falling like cells^-6) is below the residual's
#: round-off, and each solve costs 2-3x the second-order one (medians of three warm solves
#: at 2048 cells on the 2-core development machine: 0.095 s against 0.032 s on the
#: divergence cell, 0.042 s against 0.022 s on a centrifugal pressure cell); use order 2
#: (and Richardson) on finer grids
MAX_CELLS_HIGH_ORDER = 1024
#: smallest packing limit nu_max: below random loose packing (~0.55) with a margin
MIN_NU_MAX = 0.5
#: peak memory of a steady solve per cell [bytes] by order, measured as the growth of the
#: peak resident memory (2-core machine): 20 MB at 8192 cells (order 2), 14 and 20 MB at
#: 4096 cells (orders 4 and 6)
BYTES_PER_CELL = {2: 2.5e3, 4: 3.5e3, 6: 5e3}
#: wall time of one steady solve per cell [s] by order, after compilation, measured at
#: 2048-8192 cells: 0.155 s at 8192 cells (order 2, divergence cell), 0.21 s at 4096 cells
#: (order 6); a model with friction runs a continuation of several solves (FRICTION_FACTOR)
SECONDS_PER_CELL = {2: 2e-5, 4: 3e-5, 6: 5e-5}
FRICTION_FACTOR = 4.0


def estimate(cells: int, order: int = 2, friction: bool = False) -> tuple[float, float]:
    """Estimated peak memory [bytes] and time after compilation [s] of a Couette solve."""
    seconds = SECONDS_PER_CELL[order] * cells * (FRICTION_FACTOR if friction else 1.0)
    return BYTES_PER_CELL[order] * cells, seconds


def available_memory() -> float | None:
    """Memory available to a new allocation [bytes] (Linux MemAvailable), if known."""
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return float(line.split()[1]) * 1024.0
    except OSError:
        pass
    return None


def size_text(nbytes: float) -> str:
    for unit, scale in (("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if nbytes >= scale:
            return f"{nbytes / scale:.3g} {unit}"
    return f"{nbytes:.0f} B"


def cells_hint(cells) -> str:
    """Why there is a bound on cells, with what ``cells`` would cost."""
    if not isinstance(cells, int) or cells <= MAX_CELLS:
        return ""
    nbytes, seconds = estimate(cells)
    return (f"; beyond {MAX_CELLS} cells the residual stalls at its round-off floor, so more "
            f"cells cannot improve the answer ({cells} cells would need about "
            f"{size_text(nbytes)} and {seconds:.3g} s per solve)")
