"""Tyre ride metrics: static loads against statics by hand, the lift share, the DLC."""

from __future__ import annotations

import math

import pytest

from harness.analysis.ride import GRAVITY, lift_share, static_loads, tyre_ride
from harness.check.compare import Tolerance
from harness.equations.deformation import assemble
from harness.inputs.iso8608 import IsoClass
from harness.model.zoo import load_vehicle
from harness.testing import assert_close

#: Static loads against the lever rule: one 4x4 solve and sums of weight-sized forces.
STATICS = Tolerance("STATIC_LOAD_RTOL", 1e-12, "round-off of one solve of S q = f_g and of "
                    "the tyre's force at q_s (kN-sized terms)")


def test_quarter_car_tyre_carries_the_whole_weight():
    model = load_vehicle("quarter_car")
    v = model.values
    got = static_loads(model, assemble(model))
    assert_close("tyre load", got["tyre"], (v["mw"] + v["mb"]) * GRAVITY, STATICS)


def test_half_car_loads_follow_the_lever_rule():
    """Front: its axle plus the body's weight times b2 / (b1 + b2); rear likewise. Negative
    control: the lever rule the wrong way round (b1 for the front) does not hold."""
    model = load_vehicle("half_car")
    v = model.values
    got = static_loads(model, assemble(model))
    span = v["b1"] + v["b2"]
    front = (v["m1"] + v["m3"] * v["b2"] / span) * GRAVITY
    rear = (v["m2"] + v["m3"] * v["b1"] / span) * GRAVITY
    assert_close("front tyre", got["tyre_front"], front, STATICS)
    assert_close("rear tyre", got["tyre_rear"], rear, STATICS)
    with pytest.raises(AssertionError):
        assert_close("front, wrong lever", got["tyre_front"],
                     (v["m1"] + v["m3"] * v["b1"] / span) * GRAVITY, STATICS)


def test_lift_share_is_the_gaussian_tail():
    assert lift_share(0.5) == pytest.approx(0.5 * math.erfc(2 / math.sqrt(2)), rel=1e-15)
    assert lift_share(0.5) == pytest.approx(0.022750131948179, rel=1e-12)  # Phi(-2)
    assert lift_share(0.0) == 0.0


def test_dlc_grows_with_road_class_as_its_square_root():
    """The dynamic load's variance is linear in Gd(n0): class D (4x C's Gd) doubles the DLC.
    Negative control: the same class does not."""
    model = load_vehicle("half_car")
    mat = assemble(model)
    c = {t.tyre: t for t in tyre_ride(model, mat, IsoClass.C, speed=20.0)}
    d = {t.tyre: t for t in tyre_ride(model, mat, IsoClass.D, speed=20.0)}
    ratio = Tolerance("CLASS_RATIO_RTOL", 1e-10, "two quadratures of one integrand scaled by "
                      "4: quad at 1e-13 per panel")
    for tyre in c:
        assert 0 < c[tyre].dlc < 1 and c[tyre].lift_share < 1e-3
        assert_close(f"{tyre} DLC D/C", d[tyre].dlc / c[tyre].dlc, 2.0, ratio)
        with pytest.raises(AssertionError):
            assert_close(f"{tyre} DLC C/C", c[tyre].dlc / c[tyre].dlc, 2.0, ratio)


def test_a_tyre_without_static_load_has_no_dlc(monkeypatch):
    """A tyre carrying nothing (here: gravity switched off) is refused in one line."""
    from harness.errors import BadInput

    model = load_vehicle("quarter_car")
    with pytest.raises(BadInput) as info:
        tyre_ride(model, assemble(model), IsoClass.C, speed=20.0, gravity=0.0)
    assert "\n" not in str(info.value) and "tyre" in str(info.value)
