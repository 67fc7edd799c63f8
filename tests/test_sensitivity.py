"""The fault catalogue and the detection study: negative controls for every kind of check.

Each fault kind is applied inside a real engine and the check that should see it must FAIL
(not ERROR: the faulty engine runs, its numbers are wrong); the unmutated engine passes the same
checks; bisection brackets a real check's threshold; bad input is one line.
"""

import pytest

from harness.check.compare import Verdict
from harness.check.detection import (
    Road,
    bisect,
    control,
    evaluate,
    prepare,
    threshold,
)
from harness.check.faults import SIZE_RANGE, Fault, FaultKind, FaultyEngine, catalogue, find_fault
from harness.cli import main
from harness.engines import engine
from harness.errors import BadInput
from harness.inputs.scenarios import get_scenario
from harness.model.zoo import load_vehicle

ENGINES = ("mujoco", "exudyn")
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
    assert {f.kind for f in faults} == set(FaultKind)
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
def test_moved_point_is_refused_never_modelled_wrongly(study):
    """A body attachment point moved alone makes its element slanted: the engine refuses."""
    faulty = FaultyEngine(study.engine, _fault(study, "point-body_front", 1e-3))
    with pytest.raises(BadInput) as info:
        faulty.matrices(study.model)
    assert "\n" not in str(info.value) and "suspension_front" in str(info.value)
    assert evaluate(study, faulty, "matrices").verdict is Verdict.ERROR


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
@pytest.mark.xfail(strict=True, raises=AssertionError,
                   reason="on bump-10 and cleat-10, the roads of this fixture, the error-model "
                   "bounds exceed c3 x 1.001's effect in both engines; crosscheck sensitivity "
                   "shows MuJoCo catching it on smooth-bump-10, convergence-10, pothole-15 and "
                   "iso-b-20 (test_negative_controls), Exudyn at dt 1e-3 on none (issue 11)")
def test_response_check_fails_on_tenth_of_percent(study):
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
