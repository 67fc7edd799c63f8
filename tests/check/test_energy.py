"""Energy drift on the conservative variant: the variant, the exact energy, the check, and the
controls of each (a damping that cannot go, a wrong free length, no gravity, a damper left on
inside an engine)."""

import dataclasses
import math
from importlib import resources

import numpy as np
import pytest

from harness.check.compare import Verdict
from harness.check.energy import (
    ENERGY_SCENARIO,
    NOT_JUDGED,
    Drift,
    EnergyCheck,
    check_energy,
    conservative,
    drift,
)
from harness.cli import main
from harness.engines import engine
from harness.equations.deformation import assemble
from harness.errors import BadInput
from harness.inputs.scenarios import get_scenario
from harness.model.zoo import load_vehicle
from harness.nonlinear.energy import MechanicalEnergy
from harness.nonlinear.integrate import trajectory
from harness.nonlinear.kinks import kink_times

#: The exact motion's energy must stay within this of the motion's own [-]: the module's bound
#: ``3 (2 e a + e^2 a^2)`` at the reference's error bar e = 8e-12 (the half car's bump, README)
#: with the half car's a = 1.6 is 8e-11, rounded up. Measured: 2.2e-11 over 9.5 s by DOP853,
#: 4.9e-13 by Radau.
EXACT_DRIFT = 1e-10
#: The control's free-length error [m]: it adds ``c dL L'`` (tyre: 2e5 N/m x 1e-8 m x the
#: tyre's few mm of travel, about 1e-5 J) to an energy of 409 J: 2e-8 of it, far above
#: ``EXACT_DRIFT``.
WRONG_FREE_LENGTH = 1e-8
#: How far the energy at t = 0 (at rest in the reference pose) may be from ``rest`` [J]: the
#: same sums at the same state, round-off of the 6500 J at rest (1e-12 J; measured 0); 1e-9
#: leaves margin and is 2e-12 of the bump's work.
AT_REST_ATOL = 1e-9
#: Work the bump must be seen to put in [J]: 409 J on the half car (measured 2026-12-24); a
#: quarter of it tells an input from round-off and from a road that did nothing.
BUMP_WORK = 100.0
#: Drift the original vehicle's dampers must show [-, of the energy put in]: they take all but
#: 3e-5 of it by the run's end (measured 1.0); half of it tells a damped vehicle from a
#: conservative one.
DAMPED_DRIFT = 0.5
#: Drift the energy without gravity's potential must show [-]: the potential the masses gain
#: and lose as they move (measured 0.79 of the bump's work); 1e-3 is far below that and far
#: above ``EXACT_DRIFT``.
NO_GRAVITY_DRIFT = 1e-3
#: The damper left on inside the engine of the control, a fraction of the described k3 [-]:
#: 0.1 % of the front suspension's damping takes 14 % of the motion's energy over 9.5 s
#: (Exudyn's bound: 3.3e-2) and about 5 % over the control's 2.5 s (bound 9e-3).
LEFT_ON = 1e-3


@pytest.fixture(scope="module")
def half_car():
    return load_vehicle("half_car")


def _run(model, t_end):
    scenario = dataclasses.replace(get_scenario(ENERGY_SCENARIO), duration=t_end)
    kinks = kink_times(scenario, model)
    energy = MechanicalEnergy(model)
    exact = trajectory(model, scenario.excitation(model), scenario.times(),
                       constants=energy.constants, method="DOP853", kinks=kinks)
    return exact, max(kinks)


def test_the_conservative_variant_has_no_damping_and_the_same_springs(any_model):
    model = any_model
    variant = conservative(model)
    m, v = assemble(model), assemble(variant)
    assert not np.any(v.K)
    np.testing.assert_array_equal(v.S, m.S)
    np.testing.assert_array_equal(v.M, m.M)
    for element in variant.elements:
        if element.damping is not None:
            assert float(variant.evaluate(element.damping, variant.values)) == 0.0


@pytest.mark.parametrize(("damping", "message"), [
    ("k3 + 10", "is not zero with its parameters zero"),
    ("k3 + c3 / 100", "c3 is a damping and also in"),
])
def test_control_a_damping_that_cannot_be_zeroed_is_refused(half_car, damping, message):
    elements = tuple(dataclasses.replace(e, damping=damping) if e.damping == "k3" else e
                     for e in half_car.elements)
    with pytest.raises(BadInput, match=message):
        conservative(dataclasses.replace(half_car, elements=elements))


def test_the_exact_motion_keeps_its_energy_and_its_controls_do_not(half_car):
    variant = conservative(half_car)
    exact, t0 = _run(variant, 2.0)
    energy = MechanicalEnergy(variant)
    rest = energy.rest(exact.u[-1])
    assert drift(energy.of(exact), exact.t, t0, rest) < EXACT_DRIFT
    # the road puts energy in: on the bump E rises from rest to about 409 J
    assert energy.of(exact)[0] == pytest.approx(rest, abs=AT_REST_ATOL)
    assert energy.of(exact)[int(round(t0 / exact.dt))] - rest > BUMP_WORK
    wrong = energy.free_lengths.copy()
    wrong[0] += WRONG_FREE_LENGTH
    off = MechanicalEnergy(variant, free_lengths=wrong)
    assert drift(off.of(exact), exact.t, t0, off.rest(exact.u[-1])) > 10 * EXACT_DRIFT
    no_gravity = energy.of(exact) - np.array([energy.gravity(q) for q in exact.q])
    assert drift(no_gravity, exact.t, t0,
                 rest - energy.gravity(np.zeros(energy.n))) > NO_GRAVITY_DRIFT
    # the original's dampers take the energy: the same check on it fails by far
    damped, _ = _run(half_car, 2.0)
    assert drift(MechanicalEnergy(half_car).of(damped), damped.t, t0, rest) > DAMPED_DRIFT


class _DamperLeftOn:
    """An engine that keeps ``LEFT_ON`` of the described k3 when handed the variant: the
    damping the conservative variant should have removed, left on inside one adapter."""

    def __init__(self, inner, k3: float) -> None:
        self.inner, self.k3 = inner, k3
        self.name, self.Integrator = inner.name, inner.Integrator
        self.default_integrator = inner.default_integrator

    def _model(self, model):
        return model.with_values({"k3": LEFT_ON * self.k3})

    def build(self, model):
        return self.inner.build(self._model(model))

    def matrices(self, model):
        return self.inner.matrices(self._model(model))

    def simulate(self, model, excitation, **options):
        return self.inner.simulate(self._model(model), excitation, **options)


@pytest.mark.crosscheck
@pytest.mark.slow
def test_exudyn_holds_its_energy_over_10_s(half_car):
    check = check_energy(half_car, [engine("exudyn")], methods=("DOP853",))
    assert check.reference_ok and check.reference["DOP853"] < EXACT_DRIFT
    assert [d.integrator for d in check.drifts] == ["generalized-alpha", "trapezoidal"]
    assert check.verdict is Verdict.PASS, check.drifts
    # generalized-alpha (rho_inf 0.9) dissipates, the trapezoidal rule conserves
    honest = check.drifts
    assert honest[1].drift < 1e-2 * honest[0].drift
    # the premise of the bound, measured: the error model holds the free motion's state
    assert all(d.free_error <= d.free_bound for d in honest), honest


@pytest.mark.crosscheck
def test_control_a_damper_left_on_inside_exudyn_fails(half_car):
    faulty = _DamperLeftOn(engine("exudyn"), half_car.values["k3"])
    check = check_energy(half_car, [faulty], t_end=3.0, methods=("DOP853",))
    assert check.reference_ok
    assert all(d.verdict is Verdict.FAIL for d in check.drifts), check.drifts
    assert check.verdict is Verdict.FAIL


@pytest.mark.crosscheck
@pytest.mark.slow
def test_mujoco_and_drake_hold_their_energy_on_a_shorter_horizon(half_car):
    check = check_energy(half_car, [engine("mujoco"), engine("drake")], t_end=3.0,
                         methods=("DOP853",))
    assert check.reference_ok
    judged = [d for d in check.drifts if d.verdict is not None]
    assert all(d.verdict is Verdict.PASS for d in judged), judged
    assert [d.integrator for d in judged] == ["rk4", "rk3-fixed", "rk2"]
    # not judged: explicit Euler by its reason, MuJoCo's first-order schemes by a bound above
    # the motion's energy (their modelled error at 1 ms, over the variant's ringing)
    skipped = [d for d in check.drifts if d.verdict is None]
    assert all((d.source, d.integrator) in NOT_JUDGED or d.bound >= 1.0 for d in skipped)
    assert {d.source for d in skipped if d.bound >= 1.0} == {"mujoco"}
    # the control of not judging explicit Euler: its undamped energy grows without bound
    euler = next(d for d in check.drifts if d.integrator == "explicit-euler")
    assert euler.drift > 1.0 and math.isnan(euler.bound)


def test_energy_command_refuses_bad_input_in_one_line(tmp_path, capsys):
    assert main(["energy", "--engines", "bullet"]) == 2
    assert capsys.readouterr().err.count("\n") == 1
    shipped = resources.files("harness.model") / "vehicles" / "half_car.toml"
    source = shipped.read_text().replace('damping = "k3"', 'damping = "k3 + 10"')
    path = tmp_path / "constant_damper.toml"
    path.write_text(source)
    assert main(["energy", "--model", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "cannot be made conservative" in err


def test_control_a_load_acting_after_the_road_is_refused():
    quarter = load_vehicle("quarter_car")
    check_energy(quarter, [], t_end=1.0, methods=("DOP853",))  # its load has no history
    loads = tuple(dataclasses.replace(ld, time="sin(2*pi*t)") for ld in quarter.loads)
    with pytest.raises(BadInput, match="a load acts after the road ends"):
        check_energy(dataclasses.replace(quarter, loads=loads), [], t_end=1.0)


@pytest.mark.parametrize(("drifted", "status"), [(1e-3, 0), (1e-1, 1)])
def test_energy_command_prints_the_table_and_exits_1_on_a_failure(monkeypatch, capsys,
                                                                   drifted, status):
    import harness.check.energy as module

    rows = (Drift("exudyn", "trapezoidal", 1.25e-4, drifted, 3e-2, 5e-3, 1e-2),
            Drift("drake", "explicit-euler", 1e-3, 1e22, math.nan, math.nan, 60.0,
                  NOT_JUDGED["drake", "explicit-euler"]))
    made = EnergyCheck("half_car", 0.47, 10.0, 0.015, 1.6, {"DOP853": 2e-11, "Radau": 5e-13},
                       rows)
    monkeypatch.setattr(module, "check_energy", lambda model, engines: made)
    assert main(["energy", "--engines", "exudyn", "drake"]) == status
    out = capsys.readouterr().out
    assert "DOP853 2.0e-11, Radau 5.0e-13" in out and "not judged (explicit Euler" in out
    assert ("fail" in out) == (status == 1)


def test_control_a_check_that_judged_no_integrator_is_an_error_not_a_pass():
    judged = Drift("exudyn", "trapezoidal", 1.25e-4, 1e-3, 3e-2, 5e-3, 1e-2)
    unjudged = Drift("drake", "explicit-euler", 1e-3, 1e22, math.nan, math.nan, 60.0,
                     NOT_JUDGED["drake", "explicit-euler"])
    check = EnergyCheck("half_car", 0.47, 10.0, 0.015, 1.6, {"DOP853": 2e-11}, (unjudged,))
    assert check.verdict is Verdict.ERROR
    assert dataclasses.replace(check, drifts=(judged, unjudged)).verdict is Verdict.PASS



def test_a_row_not_judged_is_strict_json():
    import json

    row = Drift("drake", "explicit-euler", 1e-3, 1e22, math.nan, math.nan, 60.0,
                NOT_JUDGED["drake", "explicit-euler"])
    text = json.dumps(row.to_json(), allow_nan=False)  # the control: NaN would raise here
    assert json.loads(text)["bound"] is None and json.loads(text)["verdict"] == "not judged"
