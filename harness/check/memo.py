"""A scenario's road, remembering its last samples by their time grid, and picklable.

The detection study's faulty engines evaluate each road on the same few grids; ``memoised``
wraps a road so that they evaluate it once. The wrapped road (``Memo``) pickles as what it is
the road of, so that the job's worker processes can run the study's units.
"""

from __future__ import annotations

import dataclasses
import hashlib
import uuid

import numpy as np

from harness.inputs.excitation import Excitation, InputSample
from harness.inputs.scenarios import Scenario
from harness.model.description import Model

__all__ = ["KEPT_MEMORIES", "Memo", "memoised"]

#: Memories of roads a worker process keeps for the units it runs (``Memo``): a study has one
#: per scenario, the convergence scenario and each control road.
KEPT_MEMORIES = 16
#: Each unpickled road's memory, by its ``Memo.token``, oldest first.
_MEMORIES: dict[str, dict] = {}


def memoised(excitation: Excitation, scenario: Scenario, model: Model, *,
             size: int = 8) -> Excitation:
    """The same excitation (``scenario``'s road on ``model``), remembering its last ``size``
    samples by their time grid (``Memo``): picklable, for the job's worker processes."""
    return dataclasses.replace(excitation, function=Memo(
        scenario, model, size, uuid.uuid4().hex, {"road": excitation.function}))


@dataclasses.dataclass(frozen=True)
class Memo:
    """A scenario's road function, remembering its last ``size`` samples by their time grid.

    Every faulty engine evaluates the road on the same few grids (steps, half steps), and an
    ISO road is a sum of hundreds of cosines at every sample. A grid is known by its length
    and a 128-bit BLAKE2 digest of its bytes (not the bytes, which a fine grid makes large).
    It pickles as its scenario, model, size and token: where it is unpickled (a worker) the
    road is rebuilt from them at the first call (the same samples: a road is a deterministic
    function of its scenario, seed included), and every copy of one memo unpickled in that
    process shares one memory (of the ``KEPT_MEMORIES`` last tokens), as the units of the job's
    own process share the original's.

    Parameters
    ----------
    scenario : Scenario
    model : Model
    size : int
        Grids remembered [-], at least 1.
    token : str
        Names this memo's memory across processes.
    state : dict
        ``"road"``: the road's function once built; ``"samples"``: the samples by grid key.
    """

    scenario: Scenario
    model: Model
    size: int
    token: str
    state: dict = dataclasses.field(default_factory=dict, compare=False, repr=False)

    def __reduce__(self):
        return (_revived, (self.scenario, self.model, self.size, self.token))

    def __call__(self, t: np.ndarray) -> InputSample:
        grid = np.ascontiguousarray(t, dtype=float)
        key = (grid.size, hashlib.blake2b(grid.tobytes(), digest_size=16).digest())
        cache = self.state.setdefault("samples", {})
        if key not in cache:
            if len(cache) >= self.size:
                cache.pop(next(iter(cache)))
            if "road" not in self.state:
                self.state["road"] = self.scenario.excitation(self.model).function
            cache[key] = self.state["road"](t)
        return cache[key]


def _revived(scenario: Scenario, model: Model, size: int, token: str) -> Memo:
    """An unpickled ``Memo``: this process's memory of ``token`` (a new one if none)."""
    if token not in _MEMORIES:
        while len(_MEMORIES) >= KEPT_MEMORIES:
            _MEMORIES.pop(next(iter(_MEMORIES)))
        _MEMORIES[token] = {}
    return Memo(scenario, model, size, token, _MEMORIES[token])
