"""Every registry of the toolbox has one shape: ``register_...(..., replace=False)``
refuses a different entry under a registered name, leaves an equal one as it is,
replaces with ``replace=True`` and returns the entry; ``unregister_...(name)``
removes the entry and returns it, and refuses an unknown name, naming the known ones.

Each registry is driven through a small adapter: ``register(v)`` registers the
test's entry number ``v`` (a new object at each call, so that two calls with the
same ``v`` build equal, not identical, entries: a definition run twice), ``tag``
reads ``v`` back from an entry."""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import pytest

import adaptive_hinf as ah
from adaptive_hinf import certificates, comparison, controllers, sweep
from adaptive_hinf.sweep import _families

# --- module-level functions the entries hold (the same objects at every call) ---------

def reg_scenario(gain: float = 1.0, name: str | None = None):
    """A scenario factory with one keyword, for the sweep families' registry."""
    raise AssertionError("never built: only its signature is read")


def reg_design_set(kwargs, T, response=None):
    return ""


def other_design_set(kwargs, T, response=None):
    return "always outside"


def reg_plant_scenario(omega, amplitude, pole_mass_scale):
    raise AssertionError("never built")


def reg_disturbance(base, seed):
    raise AssertionError("never built")


def reg_build(plant, base, gain):
    raise AssertionError("never built")


def reg_certificate(run):
    return {}


FACTORY = f"{__name__}:reg_scenario"


@dataclass
class Registry:
    """How one registry is driven: its test name, the words its refusal uses."""

    label: str                                   # how the refusal names the registry
    name: str                                    # the name the test registers under
    register: Callable[..., Any]                 # register(v, replace=...) -> returned
    unregister: Callable[[str], Any]
    names: Callable[[], list]                    # the registered names, in order
    current: Callable[[], Any]                   # the entry under ``name`` (or None)
    tag: Callable[[Any], float]                  # v of an entry
    entry_of: Callable[[Any], Any] = lambda returned: returned   # the entry a call returns


def _plant_family(v, **kw):
    return ah.register_family(ah.PlantFamily(
        "reg_family", 1, parameters=[ah.Parameter("gain", float(v), positive=True)],
        body="f = 0.0\ng = gain"), **kw)


def _sweep_family(v, **kw):
    return sweep.register_family(FACTORY, {"gain": sweep.Uniform(0.0, float(v))},
                                 design_set=reg_design_set, **kw)


def _comparison_plant(v, **kw):
    return comparison.register_plant(comparison.ComparisonPlant(
        "reg_plant", "the registry's plant", "theorem1_reg", reg_plant_scenario,
        omega=float(v), amplitude=0.0,
        disturbances=dict.fromkeys(comparison.DISTURBANCES, reg_disturbance),
        initial_state={"plant": [0.0, 0.0]}), **kw)


def _comparison_baseline(v, **kw):
    return comparison.register_baseline(comparison.ComparisonBaseline(
        "reg_baseline", reg_build, knob="k", tuned_gains={"cart_pendulum": float(v)}), **kw)


def _certificate_kind(v, **kw):
    return certificates.register("reg_kind", reg_certificate, options=("rho",),
                                 design=f"design {v}", **kw)


def _tracking_law(v, **kw):
    return controllers.register_law(controllers.TrackingLaw(
        "reg_law", parameters=("kr",), robust_term=f"{float(v)} * _s",
        descriptions={"k_kr": "a gain"}), **kw)


REGISTRIES = {
    "plant families": Registry(
        "plant family", "reg_family", _plant_family, ah.unregister_family,
        lambda: list(ah.FAMILIES), lambda: ah.FAMILIES.get("reg_family"),
        lambda e: e.parameters[0].default),
    "sweep families": Registry(
        "sweep family", FACTORY, _sweep_family, sweep.unregister_family,
        lambda: list(sweep.DEFAULT_PERTURBATIONS),
        lambda: sweep.DEFAULT_PERTURBATIONS.get(FACTORY),
        lambda table: table["gain"].high, entry_of=lambda returned: returned[0]),
    "comparison plants": Registry(
        "comparison plant", "reg_plant", _comparison_plant, comparison.unregister_plant,
        lambda: list(comparison.PLANTS), lambda: comparison.PLANTS.get("reg_plant"),
        lambda e: e.omega),
    "comparison baselines": Registry(
        "comparison baseline", "reg_baseline", _comparison_baseline,
        comparison.unregister_baseline, lambda: list(comparison.BASELINES),
        lambda: comparison.BASELINES.get("reg_baseline"),
        lambda e: e.tuned_gains["cart_pendulum"]),
    "certificate kinds": Registry(
        "certificate of kind", "reg_kind", _certificate_kind, certificates.unregister,
        lambda: list(certificates.registered()),
        lambda: certificates.registered().get("reg_kind"),
        lambda e: float(e.design.split()[-1])),
    "tracking laws": Registry(
        "law of kind", "reg_law", _tracking_law, controllers.unregister_law,
        lambda: list(controllers.tracking_laws()),
        lambda: controllers.tracking_laws().get("reg_law"),
        lambda e: float(e.robust_term.split()[0])),
}


@pytest.fixture(params=list(REGISTRIES), ids=list(REGISTRIES))
def reg(request):
    """One registry; afterwards its names are those it had before the test."""
    registry = REGISTRIES[request.param]
    before = registry.names()
    assert registry.name not in before
    yield registry
    if registry.name in registry.names():
        registry.unregister(registry.name)
    assert registry.names() == before


def test_register_returns_the_entry_it_registers(reg):
    returned = reg.register(1)
    assert reg.entry_of(returned) is reg.current()
    assert reg.tag(reg.current()) == 1.0
    assert reg.names()[-1] == reg.name


def test_a_different_entry_under_a_registered_name_is_refused(reg):
    reg.register(1)
    first = reg.current()
    with pytest.raises(ValueError) as info:
        reg.register(2)
    message = str(info.value)
    assert reg.label in message and repr(reg.name) in message
    assert "pass replace=True to replace it" in message
    assert reg.current() is first and reg.tag(first) == 1.0


def test_an_equal_entry_registered_again_leaves_the_registered_one(reg):
    returned = reg.register(1)
    names = reg.names()
    again = reg.register(1)            # a new object, equal to the registered one
    assert reg.current() is reg.entry_of(returned)
    assert reg.entry_of(again) is reg.current()
    assert reg.names() == names


def test_replace_true_replaces_in_place(reg):
    reg.register(1)
    names = reg.names()
    returned = reg.register(2, replace=True)
    assert reg.tag(reg.current()) == 2.0
    assert reg.entry_of(returned) is reg.current()
    assert reg.names() == names        # the name keeps its place


def test_replace_true_registers_a_new_name(reg):
    reg.register(3, replace=True)
    assert reg.tag(reg.current()) == 3.0


def test_unregister_returns_the_entry_and_removes_it(reg):
    reg.register(1)
    entry = reg.current()
    removed = reg.unregister(reg.name)
    assert reg.entry_of(removed) is entry
    assert reg.name not in reg.names() and reg.current() is None
    reg.register(2)                    # the name is free again, without replace
    assert reg.tag(reg.current()) == 2.0


def test_unregistering_an_unknown_name_names_the_known_ones(reg):
    known = reg.names()
    with pytest.raises(ValueError) as info:
        reg.unregister(reg.name)
    message = str(info.value)
    assert repr(reg.name) in message
    assert known and all(repr(k) in message for k in known)
    with pytest.raises(ValueError, match="registered"):
        reg.unregister(None)
    assert reg.names() == known


# --- what is particular to one registry ------------------------------------------------

def test_a_sweep_family_without_a_check_keeps_the_one_registered():
    table = {"gain": sweep.Uniform(0.0, 1.0)}
    sweep.register_family(FACTORY, table, design_set=reg_design_set)
    try:
        # the same table and no check: the entry as it is, its check kept
        assert sweep.register_family(FACTORY, dict(table)) == (table, reg_design_set)
        # the same table with another check is another entry
        with pytest.raises(ValueError, match=re.escape(
                f"a different sweep family {FACTORY!r} is registered already")):
            sweep.register_family(FACTORY, table, design_set=other_design_set)
        assert _families.DESIGN_SETS[FACTORY] is reg_design_set
        # replacing the table alone keeps the check
        new = {"gain": sweep.Uniform(0.0, 2.0)}
        assert sweep.register_family(FACTORY, new, replace=True) == (new, reg_design_set)
    finally:
        removed = sweep.unregister_family(FACTORY)
    assert removed == ({"gain": sweep.Uniform(0.0, 2.0)}, reg_design_set)
    assert FACTORY not in _families.DESIGN_SETS


def test_a_certificate_kind_with_other_options_is_another_entry():
    entry = certificates.register("reg_kind", reg_certificate, options=("rho",))
    try:
        with pytest.raises(ValueError, match="pass replace=True"):
            certificates.register("reg_kind", reg_certificate, options=("alpha",))
        assert certificates.registered()["reg_kind"] is entry
    finally:
        certificates.unregister("reg_kind")


def test_a_replaced_baseline_keeps_its_place_in_the_comparison():
    _comparison_baseline(1)
    try:
        order = list(comparison.CONTROLLERS["cart_pendulum"])
        _comparison_baseline(2, replace=True)
        assert list(comparison.CONTROLLERS["cart_pendulum"]) == order
        assert comparison.TUNED_GAINS[("cart_pendulum", "reg_baseline")] == 2.0
    finally:
        comparison.unregister_baseline("reg_baseline")
    assert "reg_baseline" not in comparison.CONTROLLERS["cart_pendulum"]


def test_the_toolbox_entries_cannot_be_replaced_by_accident():
    """Registering a name the toolbox uses with another entry is refused."""
    cart = ah.FAMILIES["cart_pendulum"]
    with pytest.raises(ValueError, match="plant family 'cart_pendulum'"):
        ah.register_family(ah.PlantFamily("cart_pendulum", 1, parameters=[],
                                          body="f = 0.0\ng = 1.0"))
    assert ah.FAMILIES["cart_pendulum"] is cart
    # the toolbox's own entry registered again (a module run twice) is kept
    assert ah.register_family(cart) is cart
    with pytest.raises(ValueError, match="law of kind 'hinf'"):
        controllers.register_law(controllers.TrackingLaw("hinf"))
