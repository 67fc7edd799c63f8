"""The fault catalogue and the detection study: negative controls for every kind of check.

Each fault kind is applied inside a real engine and the check that should see it must FAIL
(not ERROR: the faulty engine runs, its numbers are wrong); the unmutated engine passes the same
checks; bisection brackets a real check's threshold; bad input is one line.
"""

import dataclasses
import json

import numpy as np
import pytest

from harness.check.compare import Verdict, compare_responses
from harness.check.detection import (
    Road,
    bisect,
    control,
    evaluate,
    prepare,
    threshold,
)
from harness.check.faults import (
    OUTSIDE_CATALOGUE,
    SIZE_RANGE,
    Fault,
    FaultKind,
    FaultyEngine,
    catalogue,
    find_fault,
)
from harness.check.sensitivity import NIGHTLY_SEEDS
from harness.check.substeps import MAX_SUBSTEPS, simulate, steps_of
from harness.cli import main
from harness.engines import engine
from harness.errors import BadInput
from harness.inputs.scenarios import get_scenario
from harness.model.zoo import load_vehicle
from harness.nightly.record.reader import read_back

ENGINES = ("mujoco", "exudyn", "drake")
#: Response checks of the engine tests: a bump with jumps in u' and a smooth short cleat.
SCENARIOS = ("bump-10", "cleat-10")


@pytest.fixture(scope="module", params=ENGINES)
def study(request):
    """The true reference for one engine (a missing engine fails here, it is never skipped)."""
    model = load_vehicle("half_car")
    return prepare(engine(request.param), model,
                   tuple(get_scenario(n) for n in SCENARIOS))


def _fault(study, name: str, size: float | None = None) -> Fault:
    fault = find_fault(catalogue(study.model), name)
    return fault if size is None else fault.with_size(size)


def _verdict(study, name: str, check: str, size: float | None = None) -> Verdict:
    faulty = FaultyEngine(study.engine, _fault(study, name, size))
    return evaluate(study, faulty, check).verdict


# -- the catalogue and bad input (no engine) ---------------------------------------------------
def test_catalogue_has_thirty_faults_of_every_kind(half_car):
    faults = catalogue(half_car)
    assert len(faults) >= 30
    assert len({f.name for f in faults}) == len(faults)
    assert {f.kind for f in faults} == set(FaultKind) - OUTSIDE_CATALOGUE
    assert {f.target[0] for f in faults if f.kind is FaultKind.PARAMETER} == set(
        half_car.parameters)


@pytest.mark.parametrize("size", [0.0, -1e-3, float("nan"), float("inf"), 0.5, "big"])
def test_bad_size_is_one_line(size):
    with pytest.raises(BadInput) as info:
        Fault("c3", FaultKind.PARAMETER, size, "c3 off", ("c3",))
    assert "\n" not in str(info.value) and "c3" in str(info.value)


def test_discrete_fault_has_no_size(half_car):
    with pytest.raises(BadInput, match="no size"):
        find_fault(catalogue(half_car), "sign-q1").with_size(1e-3)


def test_unknown_fault_is_one_line_exit_2(capsys):
    assert main(["sensitivity", "--faults", "c9"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "c9" in err and "unknown fault" in err


def test_unsupported_fault_says_why(half_car):
    with pytest.raises(BadInput, match="preload"):
        find_fault(catalogue(half_car), "preload-missing")


def test_bisect_brackets_a_threshold():
    edge = 3e-5
    found = bisect(lambda s: s > edge, low=1e-9, high=1e-1)
    assert found.undetected < edge < found.detected
    assert found.detected / found.undetected < 3.2 + 1e-9  # 8 decades / 2^4 halvings
    assert bisect(lambda s: False, low=1e-9, high=1e-1).detected is None
    assert bisect(lambda s: True, low=1e-9, high=1e-1).undetected is None


# -- negative controls: each kind of fault FAILS the check that should see it ----------------
MATRIX_CONTROLS = [
    ("c3", 1e-6),                          # issue 11 item 5: matrix x (1 + 1e-6)
    ("k3", 1e-6),
    ("J", 1e-6),
    ("sign-q4", None),
    ("swap-q1-q2", None),
    ("roads-swapped", None),
    ("road-inverted", None),
    ("no-damper-suspension_front", None),
]


@pytest.mark.crosscheck
@pytest.mark.parametrize(("name", "size"), MATRIX_CONTROLS)
def test_matrix_check_fails_on_fault(study, name, size):
    assert _verdict(study, name, "matrices", size) is Verdict.FAIL


@pytest.mark.crosscheck
def test_moved_point_is_a_wrong_lever_arm_the_matrices_catch(study):
    """A body attachment point moved by 1 mm: the engine models the element at the moved point
    (its pitching end, ``engines.geometry``), and the matrices check fails on the lever arm;
    unmoved, it passes."""
    faulty = FaultyEngine(study.engine, _fault(study, "point-body_front", 1e-3))
    assert evaluate(study, faulty, "matrices").verdict is Verdict.FAIL
    assert evaluate(study, study.engine, "matrices").verdict is Verdict.PASS


RESPONSE_CONTROLS = [
    ("c3", 3e-2, "bump-10"),
    ("sign-q4", None, "bump-10"),          # a flipped coordinate sign
    ("roads-swapped", None, "bump-10"),
    ("road-delay", 1.0, "bump-10"),        # a one-step road delay
    ("step", 1.0, "cleat-10"),
]


@pytest.mark.crosscheck
@pytest.mark.slow
@pytest.mark.parametrize(("name", "size", "scenario"), RESPONSE_CONTROLS)
def test_response_check_fails_on_fault(study, name, size, scenario):
    assert _verdict(study, name, f"response {scenario}", size) is Verdict.FAIL


@pytest.mark.crosscheck
@pytest.mark.slow
def test_response_check_fails_on_tenth_of_percent(study, request):
    """c3 x 1.001 moves bump-10 by 5.7e-4 and cleat-10 by 4.9e-4 (peak-normalised). Exudyn at
    its own step dt / 8 is bounded by 2.9e-4 and 8.6e-5 there and sees it."""
    if study.engine.name == "mujoco":
        request.applymarker(pytest.mark.xfail(
            strict=True, raises=AssertionError,
            reason="MuJoCo's RK4 is order 1.5 on the C0 bump-10 and loses its order at "
            "cleat-10's 5 cm edge: bounds 4.8e-3 and 7.7e-4 at dt = 1e-3 s (k = 1, which "
            "harness.check.substeps derives: it catches every parameter on convergence-10, "
            "smooth-bump-10, pothole-15 and iso-b-20, test_negative_controls)"))
    verdicts = [_verdict(study, "c3", f"response {s}", 1e-3) for s in SCENARIOS]
    assert Verdict.FAIL in verdicts


@pytest.mark.crosscheck
@pytest.mark.slow
@pytest.mark.parametrize("name", ["c3", "road-delay"])
def test_order_check_fails_on_fault(study, name):
    order = f"order {study.engine.default_integrator.value}"
    assert _verdict(study, name, order) is Verdict.FAIL


@pytest.mark.crosscheck
@pytest.mark.slow
def test_mujoco_order_check_fails_on_another_integrator():
    study = prepare(engine("mujoco"), load_vehicle("half_car"), ())
    assert _verdict(study, "integrator", "order rk4") is Verdict.FAIL


# -- the unmutated engine passes; bisection on a real check ------------------------------------
@pytest.mark.crosscheck
@pytest.mark.slow
def test_unmutated_engine_passes_every_check(study):
    for check in study.checks:
        result = evaluate(study, study.engine, check)
        assert result.verdict is Verdict.PASS, (check, result.value, result.bound)


@pytest.mark.crosscheck
@pytest.mark.slow
def test_no_false_alarm_on_another_seed(study):
    result = control(study, Road.of(study, get_scenario("iso-d-10"), 1))
    assert result.verdict is Verdict.PASS, (result.check, result.value, result.bound)


@pytest.mark.crosscheck
@pytest.mark.slow
def test_bisection_brackets_the_matrix_threshold(study):
    fault = _fault(study, "c3")
    detected = {s: _verdict(study, "c3", "matrices", s) is Verdict.FAIL for s in (1e-9, 1e-5)}
    assert detected == {1e-9: False, 1e-5: True}  # the two sizes straddle detection
    found = threshold(study, fault, "matrices")
    assert 1e-9 <= found.undetected < found.detected <= SIZE_RANGE[fault.kind][0]
    assert _verdict(study, "c3", "matrices", found.detected) is Verdict.FAIL
    assert _verdict(study, "c3", "matrices", found.undetected) is Verdict.PASS


# -- each engine's own response step (harness.check.substeps) ---------------------------------
def test_substeps_are_derived_from_the_error_model(half_car):
    """k is the smallest power of two at which every parameter is predicted in reach, else the
    smallest reaching the most; a finer step reaches no more. Exudyn's second-order scheme needs
    a finer step than dt on the half car (the reason this exists), MuJoCo's RK4 does not."""
    steps = steps_of(half_car)
    assert steps is steps_of(load_vehicle())  # once per vehicle: the key is its content
    powers = [2 ** j for j in range(MAX_SUBSTEPS.bit_length())]
    for d in steps.derivations:
        counts = {k: sum(steps.effects.reach(d.source, d.integrator, p, substeps=k).reached
                         for p in half_car.parameters) for k in powers}
        everything = [k for k in powers if counts[k] == len(half_car.parameters)]
        want = everything[0] if everything else min(powers, key=lambda k: (-counts[k], k))
        assert (d.substeps, d.reached) == (want, counts[want]), d
    assert steps.substeps("exudyn", "generalized-alpha") > 1
    assert steps.substeps("mujoco", "rk4") == 1


def test_steps_of_an_altered_vehicle_are_its_own(half_car):
    """Negative control of the cache: another value of one parameter is another key."""
    other = half_car.with_values({"k1": half_car.values["k1"] * 4})
    assert steps_of(other) is not steps_of(half_car)


@pytest.mark.crosscheck
def test_response_is_stepped_finer_and_sampled_on_the_grid(half_car):
    exudyn = engine("exudyn")
    scenario = get_scenario("bump-10")
    road = scenario.excitation(half_car)
    k = steps_of(half_car).substeps(exudyn.name, exudyn.default_integrator)
    got = simulate(exudyn, half_car, road, t_end=0.2, dt=scenario.dt)
    fine = exudyn.simulate(half_car, road, t_end=0.2, dt=scenario.dt / k)
    assert k > 1 and got.dt == scenario.dt / k
    assert len(got.t) == 201 and np.array_equal(got.t, fine.t[::k])
    assert np.array_equal(got.q, fine.q[::k]) and np.array_equal(got.u, fine.u[::k])


@pytest.mark.crosscheck
@pytest.mark.slow
def test_bound_is_the_error_models_at_the_engines_step(study):
    """The bound of a response is the error model's at the step the engine took: the engine's
    own step passes, and a response at the grid step that claims the finer one fails."""
    name = "cleat-10"
    scenario, j = get_scenario(name), SCENARIOS.index(name)
    reference = study.responses[j]
    k = study.steps.substeps(study.engine.name, study.engine.default_integrator)
    own = simulate(study.engine, study.model, study.excitations[j], t_end=scenario.duration,
                   dt=scenario.dt)
    tolerance = reference.tolerance(own, study.omega_max)
    assert own.dt == tolerance.dt == scenario.dt / k
    assert compare_responses(name, own, reference.response, tolerance).verdict is Verdict.PASS
    coarse = study.engine.simulate(study.model, study.excitations[j], t_end=scenario.duration,
                                   dt=scenario.dt)
    honest = compare_responses(name, coarse, reference.response,
                               reference.tolerance(coarse, study.omega_max))
    assert honest.verdict is Verdict.PASS
    if k > 1:
        lying = dataclasses.replace(coarse, dt=own.dt)
        assert compare_responses(name, lying, reference.response, tolerance).verdict \
            is Verdict.FAIL


# -- the nightly job's detection stage -----------------------------------------------------------
NIGHTLY = ["--scenarios", "convergence-10", "--engines", "mujoco", "--no-convergence"]


def _summary(folder):
    return json.loads((folder / "summary.json").read_text())


@pytest.mark.crosscheck
@pytest.mark.slow
def test_nightly_job_shows_the_detection_table(tmp_path, half_car):
    out = tmp_path / "run"
    assert main(["run", "--out", str(out), *NIGHTLY]) == 0
    summary = _summary(out)
    table = summary["sensitivity"]
    assert summary["passed"] and table["targets"]["met"] and "sensitivity" in summary["timings_s"]
    assert {o["fault"]["name"] for o in table["outcomes"]} == {
        f.name for f in catalogue(half_car)}
    assert all(o["detected"] for o in table["outcomes"])
    assert table["config"]["seeds"] == list(NIGHTLY_SEEDS) and not table["config"]["bisection"]
    assert summary["verdict"] == "PASSED"
    markdown = (out / "summary.md").read_text()
    assert "## Detection power" in markdown and "| c3 | 0.001 relative |" in markdown
    texts = read_back(out / "convergence-10.rrd").texts
    assert any("## Detection power" in t and "| k1 |" in t for t in texts.values())


@pytest.mark.crosscheck
@pytest.mark.slow
def test_a_missed_fault_fails_the_nightly_job(tmp_path, monkeypatch, capsys):
    """Negative control: a fault below every check (c3 x (1 + 1e-9)) is uncaught: exit 1."""
    import harness.check.sensitivity as sensitivity

    tiny = Fault("c3-tiny", FaultKind.PARAMETER, 1e-9, "below every check", ("c3",))
    monkeypatch.setattr(sensitivity, "catalogue", lambda _model: (tiny,))
    out = tmp_path / "run"
    assert main(["run", "--out", str(out), *NIGHTLY, "--no-record"]) == 1
    summary = _summary(out)
    assert not summary["passed"] and summary["sensitivity"]["targets"]["uncaught"] == [
        "mujoco c3-tiny"]
    assert "sensitivity mujoco c3-tiny uncaught" in summary["verdict"]
    assert "sensitivity mujoco c3-tiny uncaught" in capsys.readouterr().out


def test_blind_spots_are_shown_not_counted(half_car, monkeypatch):
    """An uncaught fault that BLIND_SPOTS names is listed with its reason, not as a miss (the
    catalogue has none left: one is named here)."""
    from harness.check import sensitivity
    from harness.check.sensitivity import FaultOutcome, _targets

    monkeypatch.setattr(sensitivity, "BLIND_SPOTS", {("exudyn", "integrator"): "for the test"})
    fault = find_fault(catalogue(half_car), "integrator")
    outcome = FaultOutcome("exudyn", fault, (), {}, 0.0)
    targets = _targets((outcome,), {}, bisected=False, reach={})
    assert targets.met and targets.blind_spots == ("exudyn integrator",)
    assert not _targets((dataclasses.replace(outcome, engine="mujoco"),), {}, False, {}).met


def test_a_parameter_out_of_reach_is_reported_not_counted(half_car):
    """A parameter fault no response check caught counts as a miss only where the error model
    predicts a response check of the study's scenarios sees it (``check.reach``); out of reach
    it is listed with where it is seen best. Negative control: the same outcome in reach is a
    miss."""
    from harness.check.sensitivity import FaultOutcome, _targets

    steps = steps_of(half_car)
    fault = find_fault(catalogue(half_car), "k1")
    outcome = FaultOutcome("mujoco", fault, (), {}, 0.0)
    far = steps.reach("mujoco", "euler", "k1")        # first order: out of reach at dt
    near = steps.reach("exudyn", "generalized-alpha", "k1")   # at its k: in reach
    assert not far.reached and near.reached
    out = _targets((outcome,), {}, False, {"mujoco k1": far})
    assert out.responses_above_target == () and out.out_of_reach[0].startswith("mujoco k1 from ")
    missed = _targets((outcome,), {}, False, {"mujoco k1": near})
    assert missed.responses_above_target == ("mujoco k1",) and not missed.met


# -- the study's units in the job's worker processes ---------------------------------------------
def test_a_memoised_road_pickles_and_gives_the_same_samples(half_car):
    """A worker rebuilds the road from its scenario: the same samples to the bit; copies
    unpickled in one process share one memory. Negative control: the road itself (a closure
    over its profile) does not pickle, which is why the memo pickles as its scenario."""
    import pickle

    from harness.check.memo import memoised

    scenario = get_scenario("iso-b-20").with_seed(3)
    raw = scenario.excitation(half_car)
    road = memoised(raw, scenario, half_car)
    t = np.linspace(0.0, scenario.duration, 777)
    want = raw(t)
    first, second = (pickle.loads(pickle.dumps(road)) for _ in range(2))
    assert first.function.state is second.function.state is not road.function.state
    got = first(t)
    for name in ("u", "ud", "udd"):
        assert np.array_equal(getattr(got, name), getattr(want, name)), name
    assert second(t) is got  # remembered across the copies
    with pytest.raises((pickle.PicklingError, AttributeError, TypeError)):
        pickle.dumps(raw)


#: A few faults of every kind the nightly units run: the units' tests stay short.
UNIT_FAULTS = ("c3", "k1", "point-body_front", "sign-q1", "road-delay", "integrator")


def _few_faults(monkeypatch):
    import harness.check.sensitivity as sensitivity

    every = sensitivity.catalogue
    monkeypatch.setattr(sensitivity, "catalogue", lambda model: tuple(
        f for f in every(model) if f.name in UNIT_FAULTS))


@pytest.mark.crosscheck
@pytest.mark.slow
def test_the_pool_gives_the_detection_table_of_one_process(tmp_path, monkeypatch, capsys):
    """``--jobs 2`` runs the units in the workers (their lines say ``done``) and its
    sensitivity report equals ``--jobs 1``'s in every number; one ulp would show."""
    from harness.nightly import jobsbench

    _few_faults(monkeypatch)
    args = ["--scenarios", "convergence-10", "iso-b-20", "--engines", "mujoco",
            "--no-convergence", "--no-record"]
    for jobs in ("1", "2"):
        main(["run", "--out", str(tmp_path / jobs), "--jobs", jobs, *args])
    log = capsys.readouterr().err
    assert "sensitivity mujoco c3 done" in log and "sensitivity mujoco control done" in log
    a, b = _summary(tmp_path / "1"), _summary(tmp_path / "2")
    table = a["sensitivity"]
    assert {o["fault"]["name"] for o in table["outcomes"]} == set(UNIT_FAULTS)
    assert [r["check"] for r in table["controls"]["mujoco"]] == ["response iso-b-20 seed 1"]
    assert jobsbench.differences(a, b) == []
    b["sensitivity"]["outcomes"][0]["results"][0]["value"] *= 1 + 2 ** -52
    assert jobsbench.differences(a, b) == ["sensitivity"]  # negative control


@pytest.mark.crosscheck
@pytest.mark.slow
def test_a_dead_worker_costs_only_its_sensitivity_unit(monkeypatch):
    """The unit of MuJoCo carrying c3 kills its worker (twice): that unit's failure, the
    other faults' outcomes are kept, the job fails."""
    import os
    import signal

    from harness.check import trials
    from harness.nightly.pipeline import RunConfig, run
    from harness.sources import Source

    _few_faults(monkeypatch)
    parent, real = os.getpid(), trials._until_detected

    def dying(study, faulty):
        if faulty.fault.name == "c3" and os.getpid() != parent:
            os.kill(os.getpid(), signal.SIGKILL)
        return real(study, faulty)

    monkeypatch.setattr(trials, "_until_detected", dying)  # the workers fork after this
    result = run(RunConfig(engines=(Source.MUJOCO,), scenarios=("convergence-10",), jobs=2,
                           convergence=False))
    assert [(f.source, f.stage) for f in result.failures] == [("mujoco", "sensitivity mujoco c3")]
    assert "BrokenProcessPool" in result.failures[0].message and not result.passed
    names = [o.fault.name for o in result.sensitivity.outcomes]
    assert names == [f for f in UNIT_FAULTS if f != "c3"]
    assert all(o.caught_by for o in result.sensitivity.outcomes)


def test_a_unit_that_raises_is_a_failure_of_its_engine(half_car):
    """Outside its checks (whose errors are ERROR results) a unit's exception is a Failure."""
    from harness.check.trials import FaultTrial
    from harness.nightly.tasks import Failure, SensitivityTask

    class Broken:
        name = "mujoco"

        def __getattr__(self, attribute):
            raise RuntimeError(f"no {attribute}")

    fault = find_fault(catalogue(half_car), "c3")
    study = prepare(engine("mujoco"), half_car, (get_scenario("bump-10"),))
    task = SensitivityTask(FaultTrial(dataclasses.replace(study, engine=Broken()), fault,
                                      True, False))
    got = task.run()
    assert isinstance(got, Failure) and got.source == "mujoco"
    assert got.stage == "sensitivity mujoco c3"
    assert got.message == "RuntimeError: no Integrator"


@pytest.mark.crosscheck
def test_the_frequency_check_is_a_column_that_catches_a_damping_fault(half_car):
    """``crosscheck sensitivity``'s frequency column (the nightly leaves it out): k3 x 1.001
    inside MuJoCo fails the multisine road, the unmutated engine passes it."""
    from harness.check.sensitivity import SensitivityConfig, run

    config = SensitivityConfig(engines=("mujoco",), faults=("k3",), scenarios=("cleat-10",),
                               seeds=(), bisection=False, frequency=True)
    report = run(config, model=half_car)
    assert report.checks["mujoco"][-1] == "frequency"
    (outcome,) = report.outcomes
    assert "frequency" in outcome.caught_by
    assert not any(r.detected for r in report.controls["mujoco"])  # own checks, unmutated
    assert "- caught by the frequency and missed by the time responses:" in report.table()


def test_the_domains_say_what_only_one_of_them_catches():
    """Made outcomes: one fault only the frequency check sees, one only a response; a fault
    both see, or one the frequency check did not run on, is in neither list."""
    from harness.check.detection import CheckKind, CheckResult
    from harness.check.sensitivity import SensitivityConfig, SensitivityReport, Targets
    from harness.check.trials import FaultOutcome

    def result(kind, detected):
        check = "frequency" if kind is CheckKind.FREQUENCY else "response bump-10"
        return CheckResult(check, kind, Verdict.FAIL if detected else Verdict.PASS, 0.0, "")

    def outcome(name, frequency, response):
        fault = Fault(name, FaultKind.SIGN, 1.0, name, ("q1",))
        results = (result(CheckKind.RESPONSE, response),
                   *(() if frequency is None else (result(CheckKind.FREQUENCY, frequency),)))
        return FaultOutcome("mujoco", fault, results, {}, 0.0)

    outcomes = (outcome("a", True, False), outcome("b", False, True), outcome("c", True, True),
                outcome("d", None, False))
    report = SensitivityReport(SensitivityConfig(frequency=True),
                               {"mujoco": ("response bump-10", "frequency")}, outcomes, {},
                               Targets((), (), (), ()), {}, 0.0)
    assert report.domains() == {"frequency only": ("mujoco a",),
                                "time responses only": ("mujoco b",)}
    no_frequency = dataclasses.replace(report, checks={"mujoco": ("response bump-10",)})
    assert no_frequency.frequency_lines() == []
