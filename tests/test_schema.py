"""The scene-file schema: every documented key accepted, every other key refused naming the
valid ones, the [model] keys equal to what the model factories accept, the renderings, the
example files solved and round-tripped."""

from __future__ import annotations

import copy
import inspect
import json
import re
from pathlib import Path

import pytest

from granpde import _commands, cli, io, models, schema
from granpde.closures import REGISTRIES
from granpde.schema import keys as schema_keys

GALLERY = Path(__file__).parents[1] / "gallery" / "scenes"
COMBOS = [(k, f) for k, kind in schema.KINDS.items() for f in schema.FAMILIES
          if kind.families is None or f in kind.families]


def _sample(key: schema.Key):
    """A valid value of ``key``."""
    if key.default is not None:
        return key.default
    if key.example is not None:
        return key.example
    return key.choices[0]


def _place(data: dict, section: str, name: str, value) -> dict:
    head, _, sub = section.partition(".")
    table = data.setdefault(head, {})
    if sub:
        table = table.setdefault(sub, {})
    table[name] = value
    return data


def _with_key(kind: str, family: str, sec: schema.Section, key: schema.Key, value) -> dict:
    """The minimal file of ``kind``/``family`` with ``key`` set to ``value`` and the keys its
    condition (and the one-of group it is in, and the conditional keys it switches on)
    needs."""
    data = schema.example_data(kind, family)
    for group in sec.one_of:
        if key.name in group:
            for other in group:
                data.get(sec.name, {}).pop(other, None)
    if key.when:
        cond, values = key.when[0]
        _place(data, sec.name, cond, values[0])
    _place(data, sec.name, key.name, value)
    context = _lookup(data, sec.name)
    for other in sec.keys:  # required conditional keys that this choice switches on
        if (other.when and other.default is None and other.name not in context
                and any(context.get(k) in v for k, v in other.when)):
            _place(data, sec.name, other.name, other.example)
    return data


def _lookup(data: dict, dotted: str) -> dict:
    table = data
    for part in dotted.split("."):
        table = table.get(part, {})
    return table


def _used_somewhere(key: schema.Key, family: str) -> bool:
    return key.families is None or family in key.families


def _refusal(data: dict) -> str:
    with pytest.raises(io.SceneError) as info:
        io.scene_from_dict(data)
    message = str(info.value)
    assert "\n" not in message
    return message


# -- every documented key accepted ----------------------------------------------------------
@pytest.mark.parametrize(("kind", "family"), COMBOS)
def test_every_documented_key_is_accepted(kind, family):
    """Each key a scene of this kind and family uses, at its default or example value and at
    every one of its choices, in an otherwise minimal file: the file builds a scene."""
    accepted = 0
    for sec in schema.sections(kind, family):
        for key in sec.keys:
            if not _used_somewhere(key, family) or key.name in ("kind", "family"):
                continue
            values = list(key.choices) if key.choices else [_sample(key)]
            for value in values:
                data = _with_key(kind, family, sec, key, value)
                if (key.name == "order" and value > 2 and family == "ktgf_friction"):
                    assert "without frictional stress" in _refusal(data)  # a rule, documented
                    continue
                built_kind, scene, _options = io.scene_from_dict(data)
                assert built_kind == kind
                accepted += 1
                if sec.name == "model" and key.name != "family":
                    assert scene.model.options[key.name] == value, key.name
    assert accepted >= 10


# -- every other key refused ----------------------------------------------------------------
@pytest.mark.parametrize(("kind", "family"), COMBOS)
def test_unknown_keys_are_refused_naming_the_valid_ones(kind, family):
    for sec in schema.sections(kind, family):
        data = _place(schema.example_data(kind, family), sec.name, "colour", 1.0)
        message = _refusal(data)
        assert f"unknown key 'colour' in [{sec.name}]" in message
        valid = message.split("valid: ")[1].split(", ")
        expected = [k.name for k in sec.keys if _used_somewhere(k, family) and not k.when]
        assert set(expected) <= set(valid), (sec.name, message)
    message = _refusal({**schema.example_data(kind, family), "extra": {"a": 1}})
    assert "unknown section [extra]" in message
    for sec in schema.sections(kind, family):
        assert f"[{sec.name.split('.')[0]}]" in message


def test_sections_and_keys_of_another_kind_are_refused():
    shear = schema.example_data("simple_shear", "ktgf")
    assert "unknown section [numerics]" in _refusal({**shear, "numerics": {"cells": 64}})
    assert "unknown key 'wall_speed' in [drive]" in _refusal(
        _place(copy.deepcopy(shear), "drive", "wall_speed", 1.0))
    couette = schema.example_data("couette", "ktgf")
    assert "unknown section [walls.top]" in _refusal(
        _place(couette, "walls.top", "slip", "no_slip"))


@pytest.mark.parametrize(("kind", "family"), COMBOS)
def test_keys_unused_by_the_family_or_condition_are_refused(kind, family):
    """A key of this kind used only by other families, or whose condition does not hold
    (specularity on a no-slip adiabatic wall, value on a non-fixed wall), names the keys
    that are valid there."""
    refused = 0
    for sec in schema.sections(kind, family):
        for key in sec.keys:
            data = schema.example_data(kind, family)
            if not _used_somewhere(key, family):
                message = _refusal(_place(data, sec.name, key.name, _sample(key)))
                assert f"[{sec.name}] {key.name} is not used by the {family} family" in message
            elif key.when and not any(_sample(sec.key(k)) in v for k, v in key.when
                                      if sec.key(k).default is not None):
                message = _refusal(_place(data, sec.name, key.name, _sample(key)))
                assert f"[{sec.name}] {key.name} is not used with" in message
                assert key.condition() in message
            else:
                continue
            refused += 1
            valid = message.split("valid here: ")[1]
            assert all(k.name in valid for k in sec.keys
                       if _used_somewhere(k, family) and not k.when) or valid == "none"
    assert refused >= (1 if family == "mu_i" or kind == "simple_shear" else 4)


def test_the_unused_keys_the_issues_name():
    base = schema.example_data("couette", "ktgf")
    spec = _place(copy.deepcopy(base), "walls.inner", "specularity", 0.5)
    assert ('[walls.inner] specularity is not used with slip = "no_slip", temperature = '
            '"adiabatic"') in _refusal(spec)
    value = _place(copy.deepcopy(base), "walls.outer", "value", 1e-3)
    assert "[walls.outer] value is not used with temperature" in _refusal(value)
    mu_i = schema.example_data("couette", "mu_i")
    for name, val in (("order", 4), ("tol", 1e-8), ("max_iter", 10)):
        message = _refusal(_place(copy.deepcopy(mu_i), "numerics", name, val))
        assert f"[numerics] {name} is not used by the mu_i family" in message
        assert message.endswith("valid here: cells")
    shear = schema.example_data("simple_shear", "mu_i")
    assert "[material] restitution is not used by the mu_i family" in _refusal(
        _place(shear, "material", "restitution", 0.9))


# -- the [model] keys are what the factories accept ---------------------------------------
@pytest.mark.parametrize("family", schema.FAMILIES)
def test_model_keys_are_the_factory_keywords_and_closure_parameters(family):
    factory = models.FACTORIES[family]
    keywords = {k for k, p in inspect.signature(factory).parameters.items()
                if p.kind is not p.VAR_KEYWORD} - {"restitution"}
    declared = {k.name: k for k in schema.model_keys(family)}
    assert keywords | {"family"} <= set(declared)
    for key in declared.values():
        if key.name in keywords or key.name == "family":
            continue
        # a closure parameter: the factory accepts it when its closure is chosen ...
        choice = {key.when[0][0]: key.when[0][1][0]} if key.when else {}
        model = factory(**choice, **{key.name: key.default})
        owners = [ch for ch in model.choices.values() if key.name in ch.closure.params]
        assert owners, key.name
        # ... and it is refused when no chosen closure has it
        if key.when:
            other = next(c for c in _choices(declared, key.when[0][0])
                         if c not in key.when[0][1])
            with pytest.raises(ValueError, match=key.name):
                factory(**{key.when[0][0]: other}, **{key.name: key.default})


def _choices(declared, name):
    return declared[name].choices


@pytest.mark.parametrize("family", schema.FAMILIES)
def test_internal_closure_parameters_are_not_model_keys(family):
    """Parameters the factory sets itself (nu_c = nu_max, phi from friction_angle_deg) are
    not keys, and the factory refuses them."""
    declared = {k.name for k in schema.model_keys(family)}
    model = models.FACTORIES[family]()
    for ch in model.choices.values():
        for name in ch.closure.params:
            if name not in declared:
                with pytest.raises(ValueError, match=name):
                    models.FACTORIES[family](**{name: 0.5})


def test_string_options_match_the_factories():
    for family in schema.FAMILIES:
        for key in schema.model_keys(family):
            if key.type == schema.STRING and key.name != "family":
                assert key.choices, key.name
                for choice in key.choices:
                    models.build(family, **{key.name: choice})
                with pytest.raises(ValueError, match="no_such_choice"):
                    models.build(family, **{key.name: "no_such_choice"})
    # every registered closure of a role the family chooses is offered
    ktgf = {k.name: k for k in schema.model_keys("ktgf")}
    assert set(ktgf["radial"].choices) == set(REGISTRIES["radial"].names())


# -- derived defaults ------------------------------------------------------------------------
def test_defaults_come_from_the_code():
    from granpde.scenes.couette import Couette, Wall
    from granpde.solvers.steady import TOL, solve_steady

    numerics = {k.name: k for k in schema.KINDS["couette"].sections[-1].keys}
    assert numerics["cells"].default == Couette.__dataclass_fields__["cells"].default
    assert numerics["tol"].default == TOL
    assert numerics["max_iter"].default == \
        inspect.signature(solve_steady).parameters["max_iter"].default
    inner = next(s for s in schema.KINDS["couette"].sections if s.name == "walls.inner")
    assert inner.key("specularity").default == Wall().specularity
    assert tuple(f for f in models.FAMILIES if models.build(f).is_kinetic) == schema.KINETIC


# -- renderings --------------------------------------------------------------------------------
def test_describe_lists_every_key(capsys):
    for kind in schema.KINDS:
        for family in schema.FAMILIES:
            assert cli.main(["schema", kind, "--family", family]) == 0
            text = capsys.readouterr().out
            for sec in schema.sections(kind, family):
                assert f"[{sec.name}]" in text
                for key in sec.keys:
                    assert re.search(rf"^  {key.name} = ", text, re.M), (kind, key.name)
    assert cli.main(["schema"]) == 0
    text = capsys.readouterr().out
    assert all(f'kind = "{k}"' in text for k in schema.KINDS)


def test_help_carries_the_schema_summary(capsys):
    with pytest.raises(SystemExit):
        cli.main(["solve", "--help"])
    text = capsys.readouterr().out
    for kind in schema.KINDS:
        for sec in schema.sections(kind, "ktgf")[:-1]:
            assert f"[{sec.name}] " + ", ".join(k.name for k in sec.keys) in text
    assert "exit status" in text
    with pytest.raises(SystemExit):
        cli.main(["--help"])
    text = capsys.readouterr().out
    assert "``" not in text
    assert "exit status" in text


def test_example_command_prints_a_valid_file(capsys, tmp_path):
    for kind, family in COMBOS:
        assert cli.main(["schema", kind, "--family", family, "--example"]) == 0
        path = tmp_path / f"{kind}-{family}.toml"
        path.write_text(capsys.readouterr().out)
        assert io.load_scene(path)[0] == kind


def test_to_rst_is_valid_restructuredtext():
    text = schema.to_rst()
    for kind, family in COMBOS:
        for sec in schema.sections(kind, family):
            for key in sec.keys:
                assert f"``{key.name}``" in text
    docutils = pytest.importorskip("docutils.core")
    messages = []

    class Collect:
        def write(self, line):
            messages.append(line)

    docutils.publish_doctree(text, settings_overrides={
        "report_level": 2, "halt_level": 5, "warning_stream": Collect()})
    assert not messages, "".join(messages)


# -- example files ------------------------------------------------------------------------------
def test_every_kind_has_an_example_a_builder_and_a_solver():
    for name, kind in schema.KINDS.items():
        assert (GALLERY / kind.example).is_file(), name
        assert name in io.BUILDERS
        assert name in _commands.SOLVERS
    kinds = {io.load_scene(p)[0] for p in GALLERY.glob("*.toml")}
    assert kinds == set(schema.KINDS)


@pytest.mark.parametrize("path", sorted(GALLERY.glob("*.toml")), ids=lambda p: p.name)
def test_example_files_round_trip_and_solve(path, tmp_path, capsys):
    data = io.load_toml(path)
    valid = schema.validate(data)
    text = io.dump_toml(valid.as_data())
    again = schema.validate(io.load_toml(_written(tmp_path / "again.toml", text)))
    assert again.values == valid.values
    kind, scene, _options = io.scene_from_dict(data)
    assert io.scene_from_dict(io.load_toml(tmp_path / "again.toml"))[1].describe() == \
        scene.describe()
    # every key of the file is a documented key of its kind and family
    documented = {(s.name, k.name) for s in schema.sections(kind, valid.family) for k in s.keys}
    for section, table in _flat(data):
        for key in table:
            assert (section, key) in documented
    out = tmp_path / "result.json"
    assert cli.main(["solve", str(path), "--json", str(out)]) == 0
    result = json.loads(out.read_text())
    assert result["scene"] == json.loads(json.dumps(scene.describe()))
    assert capsys.readouterr().err == ""


def _written(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


def _flat(data: dict, prefix: str = ""):
    for name, table in data.items():
        if any(isinstance(v, dict) for v in table.values()):
            yield from _flat(table, f"{prefix}{name}.")
        else:
            yield f"{prefix}{name}", table


def test_dump_toml_inverts_load_toml(tmp_path):
    data = {"scene": {"kind": "couette", "name": 'a "quoted"\tname \u00e9 \\ \x7f\x00'},
            "walls": {"inner": {"slip": "no_slip"}, "outer": {}},
            "numerics": {"cells": 64, "tol": 1e-8, "flag": True, "list": [1, 2.5]}}
    assert io.load_toml(_written(tmp_path / "s.toml", io.dump_toml(data))) == data


# -- a new kind is declarations in one place ---------------------------------------------------
def test_a_new_kind_is_validated_and_documented_from_its_declaration(monkeypatch):
    gravity = schema.Section("gravity", (schema.Key(
        "g", schema.NUMBER, "gravity along -z", "m/s^2", default=9.81,
        range=schema.Range(0.0, 100.0), example=9.81),), "gravity")
    depth = schema.Kind("couette_depth", "a Couette cell with depth",
                        (schema_keys.MATERIAL, gravity), "couette_depth.toml")
    monkeypatch.setitem(schema.KINDS, "couette_depth", depth)
    data = schema.example_data("couette_depth", "ktgf")
    valid = schema.validate(data)
    assert valid.values["gravity"] == {"g": 9.81}
    with pytest.raises(schema.SceneError, match=r"\[gravity\] g must be a number in \[0, 100\]"):
        schema.validate({**data, "gravity": {"g": -1.0}})
    assert 'kind = "couette_depth"' in schema.describe("couette_depth")
    assert "[gravity] g" in schema.epilog()
    assert "couette_depth" in schema.to_rst()
