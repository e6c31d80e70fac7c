"""The estimator's spec (what the node records on /multiscope/config) carries the filter settings it exposes."""

from __future__ import annotations

import json

from multiscope_estimator.core.filter.config import MultiScopeConfig
from multiscope_estimator.core.spec import EstimatorSpec

IDENTITY = tuple(float(v) for v in (1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1))


def _spec(**kw: int) -> EstimatorSpec:
    return EstimatorSpec(("a", "b"), ("a_ee", "b_ee"), ("<robot/>", "<robot/>"), (IDENTITY, IDENTITY), **kw)  # type: ignore[arg-type]


def test_the_pair_cap_reaches_the_filter_and_survives_the_recorded_json() -> None:
    assert _spec().pipeline_config().filter.max_pairs_per_opp == MultiScopeConfig().max_pairs_per_opp
    spec = EstimatorSpec.from_json(_spec(max_pairs_per_opp=0).to_json())
    assert spec.max_pairs_per_opp == 0
    assert spec.pipeline_config().filter.max_pairs_per_opp == 0
    # a spec recorded before the field existed reads as the default
    recorded = json.loads(_spec(max_pairs_per_opp=0).to_json())
    del recorded["max_pairs_per_opp"]
    old = EstimatorSpec.from_json(json.dumps(recorded))
    assert old.pipeline_config().filter.max_pairs_per_opp == MultiScopeConfig().max_pairs_per_opp


def test_the_polish_switch_reaches_the_filter_and_old_specs_replay_without_it() -> None:
    assert _spec().pipeline_config().filter.refine.enabled == MultiScopeConfig().refine.enabled
    assert EstimatorSpec.from_json(_spec(refine=False).to_json()).pipeline_config().filter.refine.enabled is False
    # a spec recorded before the polish existed was estimated without it: its bag replays the same way
    recorded = json.loads(_spec(refine=True).to_json())
    del recorded["refine"]
    assert EstimatorSpec.from_json(json.dumps(recorded)).pipeline_config().filter.refine.enabled is False
