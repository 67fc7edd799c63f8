"""The recording a test makes: the smooth bump with the exact reference and fake engines 1e-3
off, shared by the recording, viewer and screenshot tests."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from harness.analysis.linear import exact_response, modes
from harness.check.compare import Tolerance, compare_matrices, compare_responses
from harness.equations.deformation import assemble
from harness.inputs.scenarios import get_scenario
from harness.model.zoo import load_vehicle
from harness.nightly import record, verdicts

#: A test bound for the fake engines, which are 1e-3 off: not a claim about any engine.
TEST_TOLERANCE = Tolerance("TEST_RTOL", 1e-2, "a test bound, not a claim")

SCENARIO = "smooth-bump-10"
RUN_PROPERTIES = {"run_id": "test-run-0001", "git_commit": "0123456789abcdef",
                  "versions": {"mujoco": "4.0.1", "exudyn": "1.13.6", "numpy": np.__version__},
                  "parameters": {"m3": 650.0, "b1": 1.2}, "seeds": [8608], "empty": [],
                  "nothing": None,
                  "model": {"name": "half_car", "origin": "harness/model/vehicles/x.toml"}}


@dataclasses.dataclass(frozen=True)
class Case:
    """Everything a recording is made from, and what it wrote."""

    model: object
    responses: dict
    comparisons: list
    matrices: dict
    matrix_checks: list
    info: record.RecordingInfo
    contents: record.RecordingContents
    report_text: str


def record_case(path: Path, sources: tuple[str, ...], *, studies=()) -> Case:
    """Record the smooth bump with the exact reference and fake engines ``sources`` (and
    convergence ``studies``, for a Work-precision tab)."""
    model = load_vehicle()
    scenario = get_scenario(SCENARIO)
    exc = scenario.excitation(model)
    mats = assemble(model)
    perturbed = {"mujoco": dataclasses.replace(mats, source="mujoco", K=mats.K * 1.001),
                 "exudyn": dataclasses.replace(mats, source="exudyn", S=mats.S * (1 - 1e-4))}
    responses = {"linear": exact_response(mats, exc, t_end=scenario.duration, dt=scenario.dt,
                                          substeps=2)}
    for source in sources:
        coarse = exact_response(perturbed[source], exc, t_end=scenario.duration,
                                dt=2 * scenario.dt)
        responses[source] = dataclasses.replace(coarse, source=source)
    comparisons = [compare_responses(SCENARIO, responses[s], responses["linear"],
                                     TEST_TOLERANCE) for s in sources]
    if len(sources) == 2:
        comparisons.append(compare_responses(SCENARIO, responses[sources[1]],
                                             responses[sources[0]], None))
    matrices = {"deformation": mats, **{s: perturbed[s] for s in sources}}
    checks = [compare_matrices(perturbed[s], mats) for s in sources]
    rows = verdicts.markdown([verdicts.response_row(c) for c in comparisons])
    text = "\n".join([f"# Cross-check of {SCENARIO}", "", *rows])
    written = record.record_scenario(
        path, scenario_name=SCENARIO, scenario_info=scenario.to_json(), model=model,
        responses=responses, comparisons=comparisons, matrices=matrices, matrix_checks=checks,
        modal={name: modes(m) for name, m in matrices.items()}, report_text=text,
        properties=RUN_PROPERTIES, studies=studies)
    return Case(model, responses, comparisons, matrices, checks, written,
                record.read_back(path), text)
