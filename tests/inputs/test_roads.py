"""Road profiles, the input they give each wheel, and the scenario registry."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy.signal import welch

from harness.check.compare import Tolerance
from harness.errors import BadInput
from harness.inputs.iso8608 import N0, IsoClass, IsoRandomRoad
from harness.inputs.profiles import (
    Cleat,
    HalfSine,
    OneMinusCosine,
    Pothole,
    Profile,
    Smoothness,
    Step,
)
from harness.inputs.road import FadeIn, excitation
from harness.inputs.scenarios import CONVERGENCE_SCENARIO, get_scenario, scenario_names
from harness.model.zoo import load_vehicle, vehicle_names
from harness.testing import assert_close

#: Relative finite-difference step, h = eps max(1, |s|): truncation (k h)^2/6 stays below 1e-8
#: for the sharpest profile here (cleat edges, k ~ 1/edge), rounding eps_mach/eps ~ 1e-10.
FD_EPS = 1e-6
#: Central differences against the exact derivative, error over the peak of the derivative.
FD_TOL = 1e-6
#: Points this many steps from a breakpoint are left out of the difference check (kinks).
FD_GUARD = 10.0
#: Offset either side of a breakpoint to measure a jump [m]; the jump of a continuous
#: derivative is then O(offset * next derivative), far below the jumps of a discontinuous one.
JUMP_OFFSET = 1e-9
#: A continuous derivative's change across JUMP_OFFSET, over its peak.
CONTINUITY_TOL = 1e-6
#: A derivative that jumps must change by at least this fraction of its peak.
JUMP_MIN = 0.1
#: Rear wheel against the front wheel shifted by the delay: only the rounding of v t - lag.
DELAY_TOL = 1e-9
#: Third-octave bands of the Welch PSD against the target band power: the class limits allow a
#: factor 2; the sum of cosines puts the exact power in each band, Welch leaks a little.
CLASS_FACTOR = 2.0
#: The geometric mean of the band ratios must be this close to 1 (a generator using the class
#: upper limit instead of the geometric mean would be off by 2).
SPECTRUM_MEAN_TOL = 0.05
#: The bands checked lie inside the synthesised band (0.01 .. 5 cycles/m) by a factor 2.
CHECK_BAND = (0.02, 2.5)
#: Welch sampling: spacing [m] (Nyquist 6.25 cycles/m > n_max), points, segment length.
WELCH_DS, WELCH_POINTS, WELCH_NPERSEG = 0.08, 1 << 16, 1 << 14
#: Variance of the synthesised lines against the PSD's integral: rounding only.
VARIANCE = Tolerance("VARIANCE_RTOL", 1e-12, "the lines' powers sum to the PSD integral exactly "
                     "for w = 2; only the rounding of 256 terms")
#: The wheelbase from the inputs' x against b1 + b2: one float addition each way.
WHEELBASE = Tolerance("WHEELBASE_RTOL", 1e-15, "one rounding of a difference of two lengths")
#: u'' = v^2 z'': v * v * z'' in the excitation against v**2 * z'' here, one rounding apart.
CHAIN_RULE = Tolerance("CHAIN_RULE_RTOL", 1e-15, "v*v and v**2 may round differently once")

PROFILES = {
    "half-sine": HalfSine(0.05, 1.0, 1.0),
    "one-minus-cosine": OneMinusCosine(0.05, 1.0, 1.0),
    "step": Step(0.03, 0.2, 0.5),
    "pothole": Pothole(0.04, 0.8, 0.15, 1.5),
    "cleat": Cleat(0.02, 0.2, 0.05, 1.0),
    "cleat-no-flat": Cleat(0.02, 0.1, 0.05, 1.0),
    "iso-c": IsoRandomRoad(IsoClass.C, seed=3),
    "iso-b-faded": FadeIn(IsoRandomRoad(IsoClass.B), 0.5, 5.0),
    "half-sine-faded": FadeIn(HalfSine(0.05, 1.0, 3.0), 0.5, 2.0),
}
BUMPS = ("half-sine", "one-minus-cosine", "pothole", "cleat", "cleat-no-flat")


def _assert_close(actual, expected, tol: float, what: str) -> None:
    """One comparison for all: max error over the peak of the expected value."""
    actual, expected = np.asarray(actual), np.asarray(expected)
    err = float(np.max(np.abs(actual - expected)) / (np.max(np.abs(expected)) + 1e-300))
    assert err <= tol, f"{what}: normalised error {err:.3g} > {tol:.3g}"


def _grid(profile: Profile) -> np.ndarray:
    """Sample distances over the profile's interesting part, away from its breakpoints."""
    s = np.linspace(-1.0, 12.0, 4001)
    for b in profile.breakpoints:
        s = s[np.abs(s - b) > FD_GUARD * FD_EPS * max(1.0, abs(b))]
    return s


@pytest.mark.parametrize("name", PROFILES)
def test_derivatives_match_central_differences(name: str) -> None:
    profile = PROFILES[name]
    s = _grid(profile)
    h = ((s + FD_EPS * np.maximum(1.0, np.abs(s))) - s)  # exactly representable steps
    exact = profile.evaluate(s)
    plus, minus = profile.evaluate(s + h), profile.evaluate(s - h)
    _assert_close((plus.z - minus.z) / (2 * h), exact.dz, FD_TOL, f"{name} dz/ds")
    _assert_close((plus.dz - minus.dz) / (2 * h), exact.ddz, FD_TOL, f"{name} d2z/ds2")


@pytest.mark.parametrize("name", PROFILES)
def test_smoothness_label_is_honest(name: str) -> None:
    """Derivatives up to the stated order are continuous at every breakpoint; the next jumps."""
    profile = PROFILES[name]
    for b in profile.breakpoints:
        left, right = profile.evaluate(b - JUMP_OFFSET), profile.evaluate(b + JUMP_OFFSET)
        for order, field in enumerate(("z", "dz", "ddz")):
            peak = np.max(np.abs(getattr(profile.evaluate(_grid(profile)), field)))
            jump = abs(float(getattr(right, field) - getattr(left, field))) / peak
            if order <= profile.smoothness:
                assert jump <= CONTINUITY_TOL, f"{name}: {field} jumps by {jump:.3g} at s={b}"
    if profile.smoothness < Smoothness.C2 and not isinstance(profile, FadeIn):
        field = ("dz", "ddz")[profile.smoothness]
        b = profile.breakpoints[0]
        peak = np.max(np.abs(getattr(profile.evaluate(_grid(profile)), field)))
        jump = abs(float(getattr(profile.evaluate(b + JUMP_OFFSET), field)
                         - getattr(profile.evaluate(b - JUMP_OFFSET), field))) / peak
        assert jump >= JUMP_MIN, f"{name}: {field} should jump at s={b}, changes by {jump:.3g}"


@pytest.mark.parametrize("name", BUMPS)
def test_bumps_start_and_end_flat(name: str) -> None:
    profile = PROFILES[name]
    first, last = profile.breakpoints[0], profile.breakpoints[-1]
    s = np.concatenate([np.linspace(first - 5.0, first, 50), np.linspace(last, last + 5.0, 50)])
    p = profile.evaluate(s)
    for field in ("z", "dz", "ddz"):
        assert np.all(getattr(p, field) == 0.0), f"{name}: {field} not zero off the bump"
    inside = profile.evaluate(np.linspace(first, last, 101)[1:-1]).z
    assert np.all(inside != 0.0), f"{name}: flat inside the bump"


def test_step_stays_up() -> None:
    step = PROFILES["step"]
    p = step.evaluate(np.array([0.0, 0.5, 0.75, 10.0]))
    np.testing.assert_array_equal(p.z, [0.0, 0.0, 0.03, 0.03])
    np.testing.assert_array_equal(p.dz[[0, -1]], [0.0, 0.0])


def test_fade_in_starts_flat_and_ends_as_the_road() -> None:
    road = IsoRandomRoad(IsoClass.D, seed=11)
    faded = FadeIn(road, 0.5, 5.0)
    before = faded.evaluate(np.linspace(-10.0, 0.5, 100))
    for field in ("z", "dz", "ddz"):
        assert np.all(getattr(before, field) == 0.0), f"fade-in: {field} before the window"
    s = np.linspace(5.5, 50.0, 200)
    after, raw = faded.evaluate(s), road.evaluate(s)
    for field in ("z", "dz", "ddz"):
        np.testing.assert_array_equal(getattr(after, field), getattr(raw, field))


@pytest.mark.parametrize("vehicle", vehicle_names())
@pytest.mark.parametrize("name", ["half-sine", "iso-b-faded"])
def test_each_wheel_sees_the_lead_wheel_delayed(vehicle: str, name: str) -> None:
    """Wheel k sees the front wheel's input delayed by (x_k - x_lead) / v (half_car: b1+b2)."""
    model, speed = load_vehicle(vehicle), 10.0
    exc = excitation(PROFILES[name], model, speed)
    x = np.array([model.evaluate(i.x, model.values) for i in model.inputs])
    lead = int(np.argmin(x))
    if vehicle == "half_car":
        b1, b2 = model.values["b1"], model.values["b2"]
        assert_close("wheelbase", x[1] - x[0], b1 + b2, WHEELBASE)
    t = np.linspace(0.0, 3.0, 3001) + 1.234e-5  # no sample on a kink of the half-sine
    now = exc(t)
    for k, xk in enumerate(x):
        delayed = exc(t - (xk - x[lead]) / speed)
        for field in ("u", "ud", "udd"):
            _assert_close(getattr(now, field)[:, k], getattr(delayed, field)[:, lead],
                          DELAY_TOL, f"{vehicle} {name} {field} of {model.inputs[k].name}")


def test_excitation_rates_are_speed_times_slopes() -> None:
    model, speed, profile = load_vehicle(), 12.5, PROFILES["pothole"]
    t = np.linspace(0.0, 0.5, 501)
    sample, road = excitation(profile, model, speed)(t), profile.evaluate(speed * t)
    np.testing.assert_array_equal(sample.u[:, 0], road.z)
    np.testing.assert_array_equal(sample.ud[:, 0], speed * road.dz)
    assert_close("u''", sample.udd[:, 0], speed**2 * road.ddz, CHAIN_RULE)


def test_start_offset_shifts_the_road() -> None:
    model, profile = load_vehicle(), PROFILES["half-sine"]
    t = np.linspace(0.0, 1.0, 11)
    shifted = excitation(profile, model, 10.0, start_offset=1.0)(t)
    np.testing.assert_array_equal(shifted.u[:, 0], profile.evaluate(1.0 + 10.0 * t).z)


def test_same_seed_same_road_bit_for_bit() -> None:
    s = np.linspace(-50.0, 500.0, 20001)
    a = IsoRandomRoad(IsoClass.B, seed=42).evaluate(s)
    b = IsoRandomRoad("b", seed=42).evaluate(s)
    for field in ("z", "dz", "ddz"):
        assert np.array_equal(getattr(a, field), getattr(b, field)), field
    c = IsoRandomRoad(IsoClass.B, seed=43).evaluate(s)
    assert not np.allclose(a.z, c.z), "seeds 42 and 43 gave the same road"


def test_variance_is_the_psd_integral() -> None:
    road = IsoRandomRoad(IsoClass.E)
    expected = IsoClass.E.gd_n0 * N0**2 * (1.0 / road.n_min - 1.0 / road.n_max)
    assert_close("variance", road.variance, expected, VARIANCE)


def _third_octave_ratios(road: IsoRandomRoad) -> np.ndarray:
    """Welch PSD of a long sampled road, power per third-octave band over the target's."""
    z = road.evaluate(np.arange(WELCH_POINTS) * WELCH_DS).z
    f, psd = welch(z, fs=1.0 / WELCH_DS, nperseg=WELCH_NPERSEG)
    ratios = []
    for centre in N0 * 2.0 ** (np.arange(-12, 15) / 3.0):
        lo, hi = centre * 2.0 ** (-1 / 6), centre * 2.0 ** (1 / 6)
        if lo < CHECK_BAND[0] or hi > CHECK_BAND[1]:
            continue
        band = (f >= lo) & (f < hi)
        measured = np.sum(psd[band]) * (f[1] - f[0])
        target = road.iso_class.gd_n0 * N0**2 * (1.0 / lo - 1.0 / hi)  # int Gd dn
        ratios.append(measured / target)
    return np.array(ratios)


@pytest.mark.parametrize("iso_class", [IsoClass.A, IsoClass.D, IsoClass.H])
def test_welch_spectrum_inside_the_class_band(iso_class: IsoClass) -> None:
    """Band-averaged Gd(n0) estimates lie between the class limits (geometric mean / 2 .. x 2)."""
    ratios = _third_octave_ratios(IsoRandomRoad(iso_class, seed=8608))
    assert len(ratios) >= 15
    estimate = iso_class.gd_n0 * ratios
    assert np.all(estimate > iso_class.lower), f"class {iso_class.name}: {estimate.min():.3g}"
    assert np.all(estimate < iso_class.upper), f"class {iso_class.name}: {estimate.max():.3g}"
    mean = math.exp(np.mean(np.log(ratios)))
    assert abs(mean - 1.0) <= SPECTRUM_MEAN_TOL, f"class {iso_class.name}: mean ratio {mean:.3g}"


def test_class_values_are_geometric_means() -> None:
    assert IsoClass.B.gd_n0 == 64e-6 and IsoClass.H.gd_n0 == 262144e-6
    assert IsoClass.A.upper == IsoClass.B.lower
    for a, b in zip(list(IsoClass)[:-1], list(IsoClass)[1:], strict=True):
        assert math.isclose(b.gd_n0 / a.gd_n0, 4.0)


# -- scenarios ----------------------------------------------------------------------------
@pytest.mark.parametrize("name", scenario_names())
def test_scenario_starts_at_rest(name: str) -> None:
    scenario = get_scenario(name)
    for vehicle in vehicle_names():
        sample = scenario.excitation(load_vehicle(vehicle))(scenario.times()[:5])
        for field in ("u", "ud", "udd"):
            assert np.all(getattr(sample, field) == 0.0), f"{name} {vehicle}: {field} at t=0"
    full = scenario.excitation(load_vehicle())(scenario.times())
    assert np.max(np.abs(full.u)) > 0.0, f"{name}: no road input at all"
    assert full.u.shape == (scenario.n_steps + 1, 2)


@pytest.mark.parametrize("name", scenario_names())
def test_scenario_json(name: str) -> None:
    scenario = get_scenario(name)
    data = json.loads(json.dumps(scenario.to_json()))
    assert data["name"] == name and data["speed_m_s"] == scenario.speed
    assert data["dt_s"] == 1e-3 and 3.0 <= data["duration_s"] <= 5.0
    assert data["profile"]["kind"] == scenario.profile.kind
    if name.startswith("iso"):
        assert data["seed"] == 8608 and data["profile"]["profile"]["seed"] == 8608


def test_scenario_seed_override() -> None:
    model, default = load_vehicle(), get_scenario("iso-b-20")
    other = get_scenario("iso-b-20", seed=1)
    assert other.to_json()["seed"] == 1 and other.seed == 1
    t = default.times()
    assert not np.allclose(default.excitation(model)(t).u, other.excitation(model)(t).u)
    again = get_scenario("iso-b-20", seed=1).excitation(model)(t)
    assert np.array_equal(other.excitation(model)(t).u, again.u)


def test_convergence_scenario_is_smooth() -> None:
    assert get_scenario(CONVERGENCE_SCENARIO).smoothness >= Smoothness.C1
    assert get_scenario("bump-10").smoothness is Smoothness.C0


# -- bad input ----------------------------------------------------------------------------
@pytest.mark.parametrize("speed", [-10.0, 0.0, math.nan, math.inf, True, "10"])
def test_bad_speed(speed) -> None:
    with pytest.raises(BadInput, match="speed"):
        excitation(PROFILES["half-sine"], load_vehicle(), speed)


@pytest.mark.parametrize("name", ["Z", "", "AB", 3])
def test_unknown_iso_class(name) -> None:
    with pytest.raises(BadInput, match="ISO 8608 class"):
        IsoClass.from_name(name)
    with pytest.raises(BadInput, match="known: A B C D E F G H"):
        IsoRandomRoad(name)


def test_unknown_scenario_lists_the_known() -> None:
    with pytest.raises(BadInput, match="known: .*bump-10.*iso-d-10"):
        get_scenario("no-such-road")


@pytest.mark.parametrize("build", [
    lambda: HalfSine(0.05, -1.0),
    lambda: OneMinusCosine(math.nan, 1.0),
    lambda: Pothole(-0.04, 0.8, 0.15),
    lambda: Pothole(0.04, 0.2, 0.15),
    lambda: Cleat(0.02, 0.2, 0.0),
    lambda: IsoRandomRoad(IsoClass.B, seed=-1),
    lambda: IsoRandomRoad(IsoClass.B, n_min=5.0, n_max=1.0),
    lambda: IsoRandomRoad(IsoClass.B, n_lines=0),
    lambda: FadeIn(IsoRandomRoad(IsoClass.B), 0.0, 0.0),
    lambda: get_scenario("bump-10", seed=3),
    lambda: get_scenario("iso-b-20", seed=-3),
])
def test_bad_profile_parameters(build) -> None:
    with pytest.raises(BadInput):
        build()
