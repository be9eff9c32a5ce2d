"""Bad and borderline scene files through the CLI's own code path: exit 2 with exactly one
line on stderr naming the offending key, never a traceback, never exit 0 with a wrong
answer. Reproducers of every case of issues 16 (scale and unit mistakes) and 17
(tracebacks and unclear errors, resources), and hypothesis strategies over the whole
documented space."""

from __future__ import annotations

import contextlib
import copy
import io as _io
import json
import math
import re
import tempfile
from pathlib import Path

import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from granpde import cli, io, schema
from granpde.scenes.couette import MAX_CELLS

COUETTE = {
    "scene": {"kind": "couette"},
    "geometry": {"r_inner": 0.05, "r_outer": 0.07},
    "drive": {"wall_speed": 1.0},
    "material": {"diameter": 2e-3, "density": 2500.0, "restitution": 0.9},
    "confinement": {"fill": 0.55},
    "model": {"family": "divergence"},
    "numerics": {"cells": 64},
}
SHEAR = {
    "scene": {"kind": "simple_shear"},
    "drive": {"shear_rate": 10.0},
    "material": {"diameter": 1e-3, "density": 2500.0},
    "confinement": {"fill": 0.55},
    "model": {"family": "ktgf"},
}


def run(data: dict | str | bytes, *extra: str, folder: Path | None = None) -> tuple[int, str, str]:
    """``granpde solve`` in-process on a scene (data, TOML text or raw bytes): status,
    stdout, stderr."""
    with contextlib.ExitStack() as stack:
        if folder is None:
            folder = Path(stack.enter_context(tempfile.TemporaryDirectory()))
        path = folder / "scene.toml"
        if isinstance(data, bytes):
            path.write_bytes(data)
        else:
            path.write_text(data if isinstance(data, str) else io.dump_toml(data))
        out, err = _io.StringIO(), _io.StringIO()
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            status = cli.main(["solve", str(path), *extra])
        return status, out.getvalue(), err.getvalue()


def changed(base: dict, **sections) -> dict:
    """``base`` with keys set (``section={"key": value}``; a value of ``None`` removes the
    key; dotted sections as ``walls__inner``)."""
    data = copy.deepcopy(base)
    for name, table in sections.items():
        head, _, sub = name.partition("__")
        target = data.setdefault(head, {})
        if sub:
            target = target.setdefault(sub, {})
        for key, value in table.items():
            if value is None:
                target.pop(key, None)
            else:
                target[key] = value
    return data


def assert_refused(status: int, err: str, *needles: str) -> None:
    assert status == 2, err
    assert err.count("\n") == 1, err
    assert err.startswith("granpde: ")
    assert "Traceback" not in err
    for needle in needles:
        assert needle in err, (needle, err)


# -- issue 16 item 3: scale and unit mistakes ---------------------------------------------------
UNIT_MISTAKES = [
    ("diameter 1 (meant mm)", changed(COUETTE, material={"diameter": 1.0}),
     "[material] diameter = 1 m is larger than any grain"),
    ("radii in mm", changed(COUETTE, geometry={"r_inner": 50.0, "r_outer": 70.0}),
     "look like millimetres"),
    ("gap of 2 grains", changed(COUETTE, geometry={"r_outer": 0.054}),
     "2 grain diameters (diameter = 0.002): a continuum model needs at least 4"),
    ("gap narrower than a grain", changed(COUETTE, geometry={"r_outer": 0.051}),
     "narrower than one grain"),
    ("diameter not far below the gap", changed(COUETTE, material={"diameter": 0.01}),
     "is 2 grain diameters"),
    ("wall speed in mm/s", changed(COUETTE, drive={"wall_speed": 1000.0}),
     "[drive] wall_speed = 1000 m/s is faster than any granular shear flow"),
    ("omega in rpm-like numbers", changed(COUETTE, drive={"wall_speed": None, "omega": 6e4}),
     "[drive] omega * r_inner = 3000 m/s"),
    ("absurd inertial number", changed(COUETTE, confinement={"fill": None, "pressure": 1e-6}),
     "inertial number"),
    ("quasi-static inertial number", changed(
        COUETTE, drive={"wall_speed": 1e-9}, confinement={"fill": None, "pressure": 1e8}),
     "inertial number"),
    ("density in g/cm^3", changed(COUETTE, material={"density": 2.5}),
     "[material] density = 2.5 kg/m^3 is below 10"),
    ("r_outer 1e20 m", changed(COUETTE, geometry={"r_outer": 1e20}),
     "[geometry] r_outer must be a number in (0, 1e+07] m, got 1e+20"),
    ("gap of 2e7 grains", changed(COUETTE, material={"diameter": 1e-6},
                                  geometry={"r_outer": 20.05}), "look like millimetres"),
    ("gap of 2e5 grains", changed(COUETTE, material={"diameter": 1e-6},
                                  geometry={"r_outer": 0.25}), "more than 100000"),
    ("tiny diameter", changed(COUETTE, material={"diameter": 1e-300}),
     "[material] diameter = 1e-300 m is below 1e-06 m"),
    ("tiny diameter, simple shear", changed(SHEAR, material={"diameter": 1e-9}),
     "[material] diameter = 1e-09 m is below"),
    ("pressure beyond crushing", changed(COUETTE, confinement={"fill": None, "pressure": 1e10}),
     "[confinement] pressure must be a number in (0, 1e+09] Pa"),
]


@pytest.mark.parametrize(("case", "data", "needle"), UNIT_MISTAKES,
                         ids=[c[0] for c in UNIT_MISTAKES])
def test_unit_mistakes_exit_2_with_a_hint(case, data, needle):
    assert_refused(*run(data)[::2], needle)


def test_negative_speeds_are_allowed_and_reported_with_their_sign(tmp_path):
    out = tmp_path / "r.json"
    status, stdout, err = run(changed(COUETTE, drive={"wall_speed": -1.0, "outer_speed": 0.2}),
                              "--json", str(out), folder=tmp_path)
    assert status == 0, err
    assert "inner wall -1 m/s, outer wall 0.2 m/s" in stdout
    assert "V = 1 m/s" not in stdout
    data = json.loads(out.read_text())
    assert data["scene"]["wall_speed"] == -1.0
    assert all(u < 0.2 for u in data["u_theta"])  # between the walls' speeds
    assert min(data["u_theta"]) > -1.0


# -- issue 17: tracebacks and unclear errors ------------------------------------------------
MU_I = changed(COUETTE, model={"family": "mu_i"}, material={"restitution": None},
               numerics={"cells": 64}, drive={"wall_speed": 0.1}, confinement={"fill": 0.6})
FRICTION = changed(COUETTE, model={"family": "ktgf_friction"})
FIXED = {"slip": "no_slip", "temperature": "fixed"}
BAD_INPUTS = [
    ("kind a list", changed(COUETTE, scene={"kind": ["couette"]}),
     "[scene] kind must be one of", "got a list"),
    ("family a table", changed(COUETTE, model={"family": {"a": 1}}),
     "[model] family must be one of", "got a table"),
    ("form a list", changed(COUETTE, model={"form": ["B2"]}), "[model] form must be one of"),
    ("pressure a list", changed(COUETTE, confinement={"fill": None, "pressure": [1.0]}),
     "[confinement] pressure must be a number"),
    ("wall value a list", changed(COUETTE, walls__inner={**FIXED, "value": [1.0]}),
     "[walls.inner] value must be a number"),
    ("section a number", {**COUETTE, "walls": 5}, "[walls] must be a table"),
    ("r_inner 1e-308", changed(COUETTE, geometry={"r_inner": 1e-308}),
     "r_outer / r_inner must be <= 1000"),
    ("r_outer 1e308", changed(COUETTE, geometry={"r_outer": 1e308}), "[geometry] r_outer"),
    ("tol a string", changed(COUETTE, numerics={"tol": "x"}),
     "[numerics] tol must be a number in [1e-14, 1e-05], got 'x'"),
    ("tol inf", changed(COUETTE, numerics={"tol": math.inf}), "[numerics] tol", "got inf"),
    ("tol 1e300", changed(COUETTE, numerics={"tol": 1e300}), "[numerics] tol"),
    ("tol zero", changed(COUETTE, numerics={"tol": 0.0}), "[numerics] tol"),
    ("max_iter 1.5", changed(COUETTE, numerics={"max_iter": 1.5}),
     "[numerics] max_iter must be an integer in [1, 10000], got 1.5"),
    ("max_iter a string", changed(COUETTE, numerics={"max_iter": "x"}), "[numerics] max_iter"),
    ("max_iter 1e12", changed(COUETTE, numerics={"max_iter": 10**12}), "[numerics] max_iter"),
    ("max_iter -1", changed(COUETTE, numerics={"max_iter": -1}), "[numerics] max_iter"),
    ("order 4.0", changed(COUETTE, numerics={"order": 4.0}),
     "[numerics] order must be one of 2, 4, 6, got 4.0"),
    ("order true", changed(COUETTE, numerics={"order": True}), "[numerics] order"),
    ("cells 64.0", changed(COUETTE, numerics={"cells": 64.0}), "[numerics] cells"),
    ("shear_rate_reg 0", changed(FRICTION, model={"shear_rate_reg": 0.0}),
     "[model] shear_rate_reg must be a number > 0"),
    ("mu_i negative wall speed", changed(MU_I, drive={"wall_speed": -0.1}),
     "[drive] the mu_i Couette solution needs the inner cylinder turning faster"),
    ("nu_max 1e-308", changed(COUETTE, model={"nu_max": 1e-308}),
     "[model] nu_max must be a number in [0.5, 0.74048]"),
    ("mu_2 = mu_s", changed(MU_I, model={"mu_s": 0.5, "mu_2": 0.5}),
     "mu_s < mu_2"),
    ("i_0 = 0", changed(MU_I, model={"i_0": 0.0}), "[model] i_0 must be a number > 0"),
    ("pressure a string", changed(COUETTE, confinement={"fill": None, "pressure": "1.0"}),
     "[confinement] pressure must be a number", "got '1.0'"),
    ("pressure true", changed(COUETTE, confinement={"fill": None, "pressure": True}),
     "[confinement] pressure must be a number", "got True"),
    ("fill true", changed(SHEAR, confinement={"fill": True}), "[confinement] fill"),
    ("order for mu_i", changed(MU_I, numerics={"order": 4}),
     "[numerics] order is not used by the mu_i family"),
    ("tol for mu_i", changed(MU_I, numerics={"tol": 1e-8}),
     "[numerics] tol is not used by the mu_i family"),
    ("specularity on a no-slip wall", changed(COUETTE, walls__inner={"specularity": 0.5}),
     "[walls.inner] specularity is not used with"),
    ("value on a non-fixed wall", changed(COUETTE, walls__outer={"value": 1e-3}),
     "[walls.outer] value is not used with"),
    ("fixed wall without a value", changed(COUETTE, walls__outer=FIXED),
     "[walls.outer] needs value"),
    ("slip on a mu_i wall", changed(MU_I, walls__inner={"slip": "no_slip"}),
     "[walls.inner] slip is not used by the mu_i family"),
    ("high order with friction", changed(FRICTION, numerics={"order": 4}),
     "[numerics] order = 4 is for models without frictional stress"),
    ("both confinements", changed(COUETTE, confinement={"pressure": 10.0}),
     "[confinement] needs exactly one of fill or pressure, got fill and pressure"),
    ("no scene section", {k: v for k, v in COUETTE.items() if k != "scene"},
     "missing section [scene]"),
    ("unknown top-level key", {**COUETTE, "colour": 1}, "unknown key 'colour' at the top"),
]
RESOURCES = [
    ("cells 1e7", changed(COUETTE, numerics={"cells": 10**7}),
     f"[numerics] cells must be an integer in [8, {MAX_CELLS}], got 10000000",
     "would need about 25 GB"),
    ("cells 2**31", changed(COUETTE, numerics={"cells": 2**31}), "[numerics] cells"),
    ("order 6 at 2048 cells", changed(COUETTE, numerics={"cells": 2048, "order": 6}),
     "[numerics] order = 6 is limited to cells <= 1024 (got 2048)"),
]


@pytest.mark.parametrize("case", BAD_INPUTS + RESOURCES, ids=[c[0] for c in BAD_INPUTS + RESOURCES])
def test_bad_inputs_exit_2_with_one_line_naming_the_key(case):
    _, data, *needles = case
    assert_refused(*run(data)[::2], *needles)


def test_a_non_utf8_scene_file_is_named(tmp_path):
    status, _, err = run(b"[scene]\nkind = \"couette\xff\"\n", folder=tmp_path)
    assert_refused(status, err, f"scene file '{tmp_path / 'scene.toml'}' is not UTF-8 text")


@pytest.mark.parametrize(("text", "needle"), [
    ("[scene\nkind = 1", "is not valid TOML"),
    ("", "missing section [scene]"),
    ("[scene]\nkind = \"couette\"\n", "missing section [model]"),
])
def test_files_that_are_not_scenes(text, needle):
    assert_refused(*run(text)[::2], needle)


def test_error_names_the_file(tmp_path):
    _status, _, err = run(changed(COUETTE, numerics={"tol": "x"}), folder=tmp_path)
    assert err.startswith(f"granpde: {tmp_path / 'scene.toml'}: [numerics] tol")


# -- wrong answers at exit 0 must be caught -------------------------------------------------
#: mu(I) with fill confinement where the root search returns a cell at a mean fill of 0.626
#: (found by random sampling; the solver's fill is not the requested 0.29)
MU_I_WRONG_FILL = changed(
    MU_I, geometry={"r_inner": 0.045, "r_outer": 0.115}, drive={"wall_speed": 0.04},
    material={"diameter": 4e-3}, confinement={"fill": 0.29}, model={"dilatancy": 0.06})


def test_mu_i_wrong_fill_is_not_an_answer(tmp_path):
    out = tmp_path / "r.json"
    status, stdout, err = run(MU_I_WRONG_FILL, "--json", str(out), folder=tmp_path)
    assert status in (2, 3), (status, stdout)
    assert err.count("\n") == 1
    if status == 3:  # refused by the solver (no steady state holds this fill)
        assert "fill 0.29" in err
    assert not out.exists()


def test_infinite_tolerance_is_not_an_answer():
    status, stdout, _err = run(changed(COUETTE, numerics={"tol": math.inf}))
    assert status == 2
    assert "Couette cell" not in stdout


# -- hypothesis: bad scene files over the whole documented space -----------------------------
NOT_NUMBERS = st.one_of(st.text(max_size=5), st.booleans(), st.lists(st.floats(), max_size=2),
                        st.just({"a": 1}))
NOT_STRINGS = st.one_of(st.floats(allow_nan=False), st.integers(-5, 5), st.booleans(),
                        st.lists(st.text(max_size=3), max_size=2), st.just({"a": "b"}))
NOT_BOOLEANS = st.one_of(st.text(max_size=5), st.integers(0, 1), st.floats(),
                        st.lists(st.booleans(), max_size=2))
IDENTIFIERS = st.from_regex(r"[a-z][a-z0-9_]{0,12}", fullmatch=True)


def _valid_base(draw, kind: str, family: str) -> dict:
    """A valid scene of ``kind`` and ``family``, with optional keys drawn at valid values."""
    data = schema.example_data(kind, family)
    if kind == "couette":
        if draw(st.booleans()):  # confinement by pressure
            data["confinement"] = {"pressure": draw(st.sampled_from([50.0, 200.0, 1e3]))}
        if draw(st.booleans()):
            data["drive"] = {"omega": 20.0}
        if family in schema.KINETIC:
            for side in ("inner", "outer"):
                wall = {"slip": draw(st.sampled_from(["no_slip", "johnson_jackson"])),
                        "temperature": draw(st.sampled_from(
                            ["adiabatic", "fixed", "johnson_jackson"]))}
                if wall["temperature"] == "fixed":
                    wall["value"] = 1e-3
                data.setdefault("walls", {})[side] = wall
            data["numerics"] = {"cells": draw(st.sampled_from([16, 64, 256])), "tol": 1e-8,
                                "order": 2 if family == "ktgf_friction" else
                                draw(st.sampled_from([2, 4, 6]))}
    return data


def _used_keys(data: dict, kind: str, family: str):
    """(section, key) of every key this scene uses (its conditions evaluated)."""
    used = schema.validate(data).used
    return [(s, k) for s in schema.sections(kind, family) for k in s.keys
            if (s.name, k.name) in used]


def _outside(draw, key: schema.Key):
    """A number outside ``key``'s range (or not finite)."""
    r = key.range
    options = [math.inf, -math.inf, math.nan]
    if r is not None and r.low is not None:
        options.append(r.low - abs(r.low) * 1e-3 - 1e-300 if not r.low_open else r.low)
        options.append(r.low - 10.0 * max(abs(r.low), 1.0))
    if r is not None and r.high is not None:
        options.append(r.high if r.high_open else r.high * (1 + 1e-9) + 1e-300)
        options.append(r.high * 10.0 + 10.0)
    if key.type == schema.INTEGER:
        options = [math.inf, r.low - 1, r.high + 1, 10 * r.high]
    return draw(st.sampled_from(options))


@st.composite
def bad_scenes(draw):
    """``(data, name)``: a bad scene file and the name its error must carry."""
    kind = draw(st.sampled_from(list(schema.KINDS)))
    takes = schema.KINDS[kind].families
    family = draw(st.sampled_from([f for f in schema.FAMILIES if takes is None or f in takes]))
    data = _valid_base(draw, kind, family)
    mutation = draw(st.sampled_from(["type", "range", "choice", "unknown", "unused",
                                     "section", "unit", "missing"]))
    used = list(_used_keys(data, kind, family))
    if mutation == "type":
        sec, key = draw(st.sampled_from(used))
        wrong = {schema.STRING: NOT_STRINGS, schema.INTEGER: st.one_of(NOT_NUMBERS, st.just(1.5)),
                 schema.BOOLEAN: NOT_BOOLEANS, schema.NUMBER: NOT_NUMBERS}[key.type]
        return _set(data, sec.name, key.name, draw(wrong)), key.name
    if mutation == "range":
        numeric = [(s, k) for s, k in used if k.type in (schema.NUMBER, schema.INTEGER)
                   and k.choices is None and k.range is not None]
        sec, key = draw(st.sampled_from(numeric))
        return _set(data, sec.name, key.name, _outside(draw, key)), key.name
    if mutation == "choice":
        sec, key = draw(st.sampled_from([(s, k) for s, k in used if k.choices]))
        bad = draw(st.text(min_size=1, max_size=8).filter(lambda t: t not in key.choices)
                   if key.type == schema.STRING else st.integers(-3, 9).filter(
                       lambda i: i not in key.choices))
        return _set(data, sec.name, key.name, bad), key.name
    if mutation == "unknown":
        sec = draw(st.sampled_from(schema.sections(kind, family)))
        name = draw(IDENTIFIERS.filter(lambda n: n not in {k.name for k in sec.keys}))
        return _set(data, sec.name, name, draw(st.floats(0.1, 10.0))), name
    if mutation == "unused":
        names = {(s.name, k.name) for s, k in used}
        unused = [(s, k) for s in schema.sections(kind, family) for k in s.keys
                  if (s.name, k.name) not in names and not (s.one_of and any(
                      k.name in g for g in s.one_of)) and s.name != "model"]
        if not unused:
            mutation = "section"
        else:
            sec, key = draw(st.sampled_from(unused))
            value = key.default if key.default is not None else (
                key.example if key.example is not None else key.choices[0])
            return _set(data, sec.name, key.name, value), key.name
    if mutation == "section":
        heads = {s.name.split(".")[0] for s in schema.sections(kind, family)}
        name = draw(IDENTIFIERS.filter(lambda n: n not in heads))
        return {**data, name: {"x": 1.0}}, name
    if mutation == "unit":
        return _unit_mistake(draw, data, kind)
    sec = draw(st.sampled_from([s for s in schema.sections(kind, family) if s.required_keys]))
    name = draw(st.sampled_from(sec.required_keys))
    head, _, sub = sec.name.partition(".")
    table = data[head][sub] if sub else data[head]
    table.pop(name)
    return data, name


def _unit_mistake(draw, data: dict, kind: str):
    choices = ["diameter", "density"] + (["radii", "speed"] if kind == "couette" else [])
    what = draw(st.sampled_from(choices))
    if what == "diameter":  # in mm
        return _set(data, "material", "diameter", draw(st.floats(0.11, 50.0))), "diameter"
    if what == "density":  # in g/cm^3
        return _set(data, "material", "density", draw(st.floats(0.5, 9.9))), "density"
    if what == "radii":  # in mm
        r_in = draw(st.floats(20.0, 500.0))
        data["geometry"] = {"r_inner": r_in, "r_outer": r_in + draw(st.floats(2.0, 100.0))}
        return data, "r_"
    speed = draw(st.floats(101.0, 9999.0)) * draw(st.sampled_from([1.0, -1.0]))
    data["drive"] = {"wall_speed": speed}
    return data, "wall_speed"


def _set(data: dict, section: str, key: str, value) -> dict:
    return changed(data, **{section.replace(".", "__"): {key: value}})


def _check_bad(scene):
    data, name = scene
    status, stdout, err = run(data)
    assert status == 2, (status, err, stdout[:200])
    assert err.count("\n") == 1, err
    assert err.startswith("granpde: ")
    assert "Traceback" not in err
    assert name in err, (name, err)


# regression cases hypothesis found (kept explicit)
REGRESSIONS = [
    # an integer key given 1.5 and a boolean given 1
    (changed(COUETTE, numerics={"cells": 1.5}), "cells"),
    (changed(COUETTE, physics={"centrifugal": 1}), "centrifugal"),
    # fill at the model's nu_max (the schema's range is the FCC bound; the scene refuses)
    (changed(COUETTE, confinement={"fill": 0.63}), "fill"),
]


@pytest.mark.parametrize("scene", REGRESSIONS, ids=[r[1] for r in REGRESSIONS])
def test_regressions(scene):
    _check_bad(scene)


@given(bad_scenes())
@example(REGRESSIONS[0])
def test_bad_scenes_exit_2_naming_the_key(scene):
    _check_bad(scene)


@pytest.mark.slow
@settings(max_examples=3000)
@given(bad_scenes())
def test_bad_scenes_exit_2_naming_the_key_long(scene):
    _check_bad(scene)


# -- the Python constructors refuse the same values ------------------------------------------
def _couette(**changes):
    from granpde import models
    from granpde.scenes.couette import Couette

    args = dict(r_inner=0.05, r_outer=0.07, wall_speed=1.0, diameter=2e-3, density=2500.0,
                fill=0.55, cells=64)
    args.update(changes)
    return Couette(models.ktgf(), **args)


def _wall(**changes):
    from granpde.scenes.couette import Wall

    return Wall(**changes)


def _shear(**changes):
    from granpde import models
    from granpde.scenes.simple_shear import SimpleShear

    args = dict(nu=0.55, shear_rate=10.0, diameter=1e-3, density=2500.0)
    args.update(changes)
    return SimpleShear(models.ktgf(), **args)


@pytest.mark.parametrize(("build", "changes", "needle"), [
    (_couette, {"fill": None, "pressure": "1.0"}, "pressure must be a number, got '1.0'"),
    (_couette, {"fill": None, "pressure": True}, "pressure must be a number, got True"),
    (_couette, {"fill": None, "pressure": [1.0]}, "pressure must be a number"),
    (_couette, {"cells": 64.0}, "cells must be an integer in [8, 8192], got 64.0"),
    (_couette, {"cells": 10**7}, "cells must be an integer in [8, 8192]"),
    (_couette, {"r_outer": 0.054}, "a continuum model needs at least 4"),
    (_couette, {"r_outer": 0.0505}, "narrower than one grain"),
    (_couette, {"r_inner": 1e-308}, "r_outer / r_inner must be <= 1000"),
    (_couette, {"r_outer": 1e308}, "r_outer must lie in (0, 1e+07]"),
    (_couette, {"diameter": 1e-9}, "more than 100000"),
    (_couette, {"inner": "no_slip"}, "inner must be a Wall"),
    (_couette, {"fill": None, "pressure": 1e-9}, "inertial number"),
    (_wall, {"temperature": "fixed", "value": [1.0]}, "value must be a number"),
    (_wall, {"slip": ["no_slip"]}, "slip must be one of 'no_slip', 'johnson_jackson'"),
    (_wall, {"specularity": "0.5"}, "specularity must be a number"),
    (_shear, {"nu": True}, "fill must be a number"),
    (_shear, {"diameter": "1e-3"}, "diameter must be a number"),
])
def test_python_constructors_give_the_same_clear_errors(build, changes, needle):
    with pytest.raises(ValueError, match=re.escape(needle)) as info:
        build(**changes)
    message = str(info.value)
    assert "\n" not in message
    assert len(message) < 300
