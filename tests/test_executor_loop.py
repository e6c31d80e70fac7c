"""The loop closed over ROS interfaces only: estimator_node -> poke_executor -> sim_node's trajectory controllers ->
simulated physics -> the drivers' topics -> estimator_node, three processes over DDS (``multiscope sim --execution
executor``). Judged on the recording: every poke made through FollowJointTrajectory goals, each guarded approach
cancelled at contact, no poke of the simulator's own, the final estimate against the no-data baseline."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from multiscope_bringup import cli

POKES = 5


def _messages(bag: Path, topic: str) -> list[Any]:
    from rosbags.highlevel import AnyReader  # noqa: PLC0415

    from multiscope_bringup.bag import typestore  # noqa: PLC0415

    with AnyReader([bag], default_typestore=typestore()) as reader:
        conns = [c for c in reader.connections if c.topic == topic]
        return [reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages(connections=conns)]


@pytest.mark.ros
@pytest.mark.slow
def test_the_executor_closes_the_loop_through_the_controllers(tmp_path: Path) -> None:
    from multiscope_estimator.core.filter.multiscope import MultiScope  # noqa: PLC0415
    from multiscope_estimator.core.spec import EstimatorSpec  # noqa: PLC0415
    from multiscope_evaluation.trials import _model  # noqa: PLC0415

    out = tmp_path / "loop"
    argv = ["sim", "--execution", "executor", "--actions", str(POKES), "--fidelity", "ideal", "--rate", "2"]
    assert cli.main([*argv, "--out", str(out)]) == 0
    results = json.loads((out / "results.json").read_text())
    events = [json.loads(m.data) for m in _messages(out / "bag", "/poke_executor/events")]
    assert [e["result"] for e in events].count("contact") == POKES, events
    assert len(results["actions"]) == POKES  # every poke the executor made, detected by the estimator
    assert _messages(out / "bag", "/sim/poke") == []  # the simulator made none of its own
    # the probe arm's goals: each approach of each poke cancelled at its contact (STATUS_CANCELED = 5), the
    # rest succeeded; the tool arm's only when the tool turned
    final: dict[bytes, int] = {}
    for msg in _messages(out / "bag", "/panda_2/fr3_arm_controller/follow_joint_trajectory/_action/status"):
        for st in msg.status_list:
            final[bytes(st.goal_info.goal_id.uuid)] = int(st.status)
    assert list(final.values()).count(5) >= 2 * POKES, final  # the fast touch and the slow one, per poke
    assert set(final.values()) <= {4, 5}, final  # succeeded or cancelled: nothing aborted
    # the final estimate against the estimator's own no-data answer on this run (its prior particles' mean)
    spec = EstimatorSpec.from_json(_messages(out / "bag", "/multiscope/config")[0].data)
    cfg = spec.pipeline_config().filter
    prior = MultiScope(_model(spec.tool), _model(spec.probe), cfg, np.random.default_rng(spec.seed)).prior_means
    baseline_cm = 100.0 * float(np.linalg.norm(prior[0][:2]))  # the truth is the nominal grasp (0, 0, 0)
    error_cm = 100.0 * results["tool"]["error"]["trans_m"]
    assert error_cm <= min(0.3, 0.5 * baseline_cm), (error_cm, baseline_cm)
