"""The registry contract: names, lookup errors, reference, provenance and validity data."""

import pytest

from granpde.closures import BULK_LUN, REGISTRIES, Closure, Registry

ALL = [(reg, name) for reg in REGISTRIES.values() for name in reg.names()]
PROVENANCE = {"V-code", "V-calc", "V-abs", "R", "M"}


def test_one_registry_per_family():
    assert set(REGISTRIES) == {
        "radial",
        "pressure",
        "viscosity",
        "conductivity",
        "dissipation",
        "frictional_pressure",
        "frictional_viscosity",
        "mu_i",
        "nonlocal_fluidity",
    }
    for family, reg in REGISTRIES.items():
        assert reg.family == family
        assert reg.signature
        assert reg.names() == sorted(reg.items)
        assert reg.names()


@pytest.mark.parametrize(("reg", "name"), ALL, ids=[f"{r.family}-{n}" for r, n in ALL])
def test_closure_record(reg, name):
    cl = reg.get(name)
    assert isinstance(cl, Closure)
    assert cl.name == name
    assert cl.family == reg.family
    assert cl.reference.strip()
    assert cl.provenance in PROVENANCE
    low, high = cl.nu_range
    assert 0.0 <= low < (1.0 if high is None else high) <= 1.0
    assert len(cl.params) == len(cl.defaults)
    assert list(cl.par()) == list(cl.defaults)
    assert callable(cl.func)
    assert callable(cl.deriv)


def test_bulk_viscosity_record():
    assert BULK_LUN.reference
    assert BULK_LUN.provenance in PROVENANCE


@pytest.mark.parametrize("reg", REGISTRIES.values(), ids=lambda r: r.family)
def test_unknown_name_lists_known_ones(reg):
    with pytest.raises(ValueError, match=f"unknown {reg.family} closure 'nope'") as info:
        reg.get("nope")
    for name in reg.names():
        assert name in str(info.value)


@pytest.mark.parametrize("key", [None, 3, ["lun"]])
def test_non_string_key_raises_value_error(key):
    with pytest.raises(ValueError, match="unknown radial closure"):
        REGISTRIES["radial"].get(key)


def test_closure_of_another_family_is_rejected():
    viscosity = REGISTRIES["viscosity"].get("gidaspow")
    with pytest.raises(ValueError, match="expected a radial closure"):
        REGISTRIES["radial"].get(viscosity)
    assert REGISTRIES["viscosity"].get(viscosity) is viscosity


def test_register_checks_family_and_duplicates():
    reg = Registry("radial", "g0(nu, nu_max, par)")
    cs = REGISTRIES["radial"].get("carnahan_starling")
    reg.register(cs)
    with pytest.raises(ValueError, match="already registered"):
        reg.register(cs)
    with pytest.raises(ValueError, match="family 'viscosity'"):
        reg.register(REGISTRIES["viscosity"].get("lun"))


def test_unknown_closure_parameter():
    with pytest.raises(ValueError, match=r"unknown parameter\(s\) \['gamma'\].*known: \['alpha'\]"):
        REGISTRIES["viscosity"].get("lun").par(gamma=1.0)
