"""`multiscope demo` runs end to end and writes its result; it refuses to overwrite."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from multiscope_bringup import cli


def test_demo_writes_result(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "run"
    assert cli.main(["demo", "--analytic", "--actions", "1", "--out", str(out)]) == 0
    data = json.loads((out / "result.json").read_text())
    assert len(data["actions"]) == 1
    assert data["commit"]
    assert "tool_err_cm" in capsys.readouterr().out
    assert data["mode"] == "analytic"
    assert cli.main(["demo", "--actions", "1", "--out", str(out)]) == 2


def test_demo_unknown_tool_is_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["demo", "--tool", "spanner", "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "unknown object 'spanner'" in err


def test_sim_demo_records_a_bag(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from rosbags.highlevel import AnyReader  # noqa: PLC0415

    out = tmp_path / "run"
    assert cli.main(["demo", "--in-process", "--actions", "2", "--out", str(out)]) == 0
    data = json.loads((out / "result.json").read_text())
    assert len(data["actions"]) == 2  # both pokes detected from the wrench streams
    with AnyReader([out / "bag"]) as reader:
        topics = {c.topic: c.msgcount for c in reader.connections}
        assert topics["/multiscope/tool/particles"] == 2
        assert topics["/panda_1/joint_states"] == topics["/panda_2/joint_states"] > 400
        conn = next(c for c in reader.connections if c.topic == "/multiscope/tool/pose")
        msgs = [reader.deserialize(raw, conn.msgtype) for _, _, raw in reader.messages(connections=[conn])]
        assert msgs[-1].header.frame_id == "panda_1_grasptarget"
        assert abs(msgs[-1].pose.pose.position.x - data["actions"][-1]["tool_mean"][0]) < 1e-12


def test_offline_estimate_of_the_demo_bag_is_bit_identical(tmp_path: Path) -> None:
    """At the demo's default, the cell fidelity: noisy joints, a 1 kHz Franka wrench, the base the cell is told."""
    out = tmp_path / "run"
    assert cli.main(["demo", "--in-process", "--actions", "2", "--seed", "3", "--out", str(out)]) == 0
    demo = json.loads((out / "result.json").read_text())
    assert cli.main(["estimate", str(out / "bag"), "--seed", "3", "--out", str(tmp_path / "est")]) == 0
    est = json.loads((tmp_path / "est" / "results.json").read_text())
    assert [a["tool"] for a in est["actions"]] == [a["tool_mean"] for a in demo["actions"]]
    assert [a["probe"] for a in est["actions"]] == [a["probe_mean"] for a in demo["actions"]]


@pytest.mark.slow
def test_random_truth_demo_with_a_user_mesh_beats_the_prior(tmp_path: Path) -> None:
    """A user's open mesh (the wrench with holes, as an STL) at a random truth for both objects, end to end.

    Judged against the no-data baseline of the same run (the estimator's initial particle mean for that seed), over
    two seeds: a do-nothing estimator scores exactly the baseline and fails. Measured at 03ccbd8: tool 0.19 and
    0.28 mm against baselines of 10.7 and 20.8 mm (0.015 x); bounds with 50 % margin.
    """
    import numpy as np  # noqa: PLC0415
    import trimesh  # noqa: PLC0415

    from multiscope_estimator.core.filter.config import MultiScopeConfig  # noqa: PLC0415
    from multiscope_estimator.core.filter.multiscope import MultiScope  # noqa: PLC0415
    from multiscope_estimator.core.geometry.objects import load_mesh, load_object  # noqa: PLC0415

    mesh = load_mesh("wrench").subdivide()
    keep = np.random.default_rng(0).random(len(mesh.faces)) > 0.01
    path = tmp_path / "my_wrench.stl"
    trimesh.Trimesh(mesh.vertices, mesh.faces[keep], process=False).export(path)
    errors, baselines = [], []
    for seed in (1, 2):
        out = tmp_path / f"run{seed}"
        argv = [
            "demo",
            "--in-process",
            "--tool",
            str(path),
            "--random-gt",
            "--seed",
            str(seed),
            "--out",
            str(out),
            "--fidelity",
            "ideal",
        ]  # fmt: skip  (the bounds were measured there; the cell's: benchmark cell)
        assert cli.main(argv) == 0
        data = json.loads((out / "result.json").read_text())
        truth = np.array(data["ground_truth"]["tool"])
        assert np.linalg.norm(truth[:2]) > 0 and data["ground_truth"]["probe"] != [0.0, 0.0, 0.0]
        assert len(data["actions"]) == 5
        errors.append(np.linalg.norm(np.array(data["actions"][-1]["tool_mean"][:2]) - truth[:2]))
        prior = MultiScope(
            load_object(str(path)), load_object("probe"), MultiScopeConfig(), np.random.default_rng(seed)
        )
        baselines.append(np.linalg.norm(prior.prior_means[0][:2] - truth[:2]))
    assert np.mean(errors) <= 0.35e-3 and np.mean(errors) <= 0.025 * np.mean(baselines), (errors, baselines)


def test_estimate_bad_bag_is_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["estimate", str(tmp_path / "nope")]) == 2
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(b"not an mcap file")
    assert cli.main(["estimate", str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 2
    assert "Traceback" not in err


def _run_twice_if_lost(run: Any) -> dict[str, Any]:
    """``run(k)`` -> results.json of a live run; a second run when the first lost messages, a failure if it does too.

    Never a skip: lost best-effort messages are how a regression of the node's ingestion shows. Loss is read from
    the estimator's final counts (the line estimator_node prints on exit) against what the recorder wrote.
    """
    first = run(0)
    if first["all_messages_received"]:
        return first
    assert first["estimator_received_source"] == "final counts"
    second = run(1)
    assert second["all_messages_received"], (first["estimator_received"], second["estimator_received"])
    return second


@pytest.mark.ros
def test_live_demo_over_dds_equals_offline(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    def run(k: int) -> dict[str, Any]:
        out = tmp_path / f"live{k}"
        capsys.readouterr()
        # the DDS path at 100 Hz: the live 1 kHz ingestion is the load benchmark's (RELIABILITY.md); the cell's
        # default fidelity is tested in process (bag and bit-identical offline estimate, above)
        assert cli.main(["demo", "--actions", "1", "--fidelity", "ideal", "--out", str(out)]) == 0
        printed = capsys.readouterr().out
        assert sum(line.startswith("poke 0:") for line in printed.splitlines()) == 1, printed  # one line per poke
        return {**json.loads((out / "results.json").read_text()), "run_dir": str(out)}

    results = _run_twice_if_lost(run)
    _check_recorded_tf(Path(results["run_dir"]) / "bag")
    assert results["estimator_received_source"] == "final counts"
    assert results["live_equals_offline"] is True
    assert len(results["actions"]) == 1
    assert results["tool"]["error"]["trans_m"] < 0.05  # one poke: the code path (accuracy: the slow tests above)
    last = results["actions"][-1]
    assert last["tool_error"] == results["tool"]["error"]  # the last action's errors are the final ones
    assert last["probe_error"] == results["probe"]["error"]
    assert 0.0 < last["latency_s"] < 10.0  # PokeEvent to pose, measured by the CLI's own subscriber
    assert 0.0 < last["live_update_s"] < 10.0  # the estimator's own wall time of that update (its status)


@pytest.mark.ros
def test_replay_of_a_fixture_reproduces_its_estimates(tmp_path: Path) -> None:
    bags = Path(__file__).resolve().parents[1] / "bags"
    assert cli.main(["estimate", str(bags / "wrench_5pokes"), "--out", str(tmp_path / "offline")]) == 0
    original = json.loads((tmp_path / "offline" / "results.json").read_text())

    def run(k: int) -> dict[str, Any]:
        out = tmp_path / f"replay{k}"
        assert cli.main(["replay", str(bags / "wrench_5pokes"), "--rate", "2", "--out", str(out)]) == 0
        return json.loads((out / "results.json").read_text())

    replayed = _run_twice_if_lost(run)
    assert replayed["live_equals_offline"] is True
    assert [a["tool"] for a in replayed["actions"]] == [a["tool"] for a in original["actions"]]


def test_replay_missing_bag_is_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["replay", str(tmp_path / "none")]) == 2
    assert capsys.readouterr().err.count("\n") == 1


def _check_recorded_tf(bag: Path) -> None:
    """The recorded /tf: the estimator's EE -> tool transform is its published pose; the simulator's link tree,
    composed from world (``/tf_static``) to the EE, is the forward kinematics of the joint state of that stamp."""
    import numpy as np  # noqa: PLC0415
    from rosbags.highlevel import AnyReader  # noqa: PLC0415
    from scipy.spatial.transform import Rotation  # noqa: PLC0415

    from multiscope_bringup.bag import typestore  # noqa: PLC0415
    from multiscope_estimator.core.sensing.kinematics import ArmKinematics  # noqa: PLC0415
    from panda_sim_bridge.core.urdf import prefixed_urdf  # noqa: PLC0415

    def matrix(t: Any) -> Any:
        out = np.eye(4)
        out[:3, :3] = Rotation.from_quat([t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w]).as_matrix()
        out[:3, 3] = [t.translation.x, t.translation.y, t.translation.z]
        return out

    with AnyReader([bag], default_typestore=typestore()) as reader:
        by = {c.topic: c for c in reader.connections}

        def read(topic: str) -> list[Any]:
            return [reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages(connections=[by[topic]])]

        tf, static, poses, states = (
            read("/tf"),
            read("/tf_static"),
            read("/multiscope/tool/pose"),
            read("/panda_1/joint_states"),
        )
    # the in-hand pose is latched on /tf_static (it holds until the next poke), never on /tf
    estimated = [t for m in static for t in m.transforms if t.child_frame_id == "multiscope_tool"]
    assert len(estimated) == len(poses) == 1, (len(estimated), len(poses))
    assert not [t for m in tf for t in m.transforms if t.child_frame_id.startswith("multiscope_")]
    assert estimated[0].header.frame_id == "panda_1_grasptarget"
    assert estimated[0].header.stamp == poses[0].header.stamp, (estimated[0].header, poses[0].header)
    p = poses[0].pose.pose.position
    t = estimated[0].transform.translation
    assert (t.x, t.y, t.z) == (p.x, p.y, p.z), (t, p)
    edges = {t.child_frame_id: t for m in static for t in m.transforms}
    assert edges["panda_1_link0"].header.frame_id == "world"
    # one moving-joint message of the simulator: compose world -> EE through the tree and compare with FK
    sim = next(m for m in tf if any(t.child_frame_id == "panda_1_link1" for t in m.transforms))
    tree = {**edges, **{t.child_frame_id: t for t in sim.transforms}}
    frame, composed = "panda_1_grasptarget", np.eye(4)
    while frame != "world":
        composed = matrix(tree[frame].transform) @ composed
        frame = tree[frame].header.frame_id
    stamp = sim.transforms[0].header.stamp
    state = next(s for s in states if s.header.stamp == stamp)
    kin = ArmKinematics(prefixed_urdf("panda_1"), "panda_1_grasptarget", matrix(edges["panda_1_link0"].transform))
    np.testing.assert_allclose(composed, kin.fk(np.asarray(state.position)[:7]), atol=1e-9)


@pytest.mark.ros
def test_active_policy_over_dds_follows_the_estimator(tmp_path: Path) -> None:
    """``--policy active``: the estimator publishes its ranking before the first poke (its prior's particles) and
    after each update, and the simulator follows it from the first poke on (no fallback to its own planner); the
    recording carries the recommendations and re-estimates identically."""
    from rosbags.highlevel import AnyReader  # noqa: PLC0415

    from multiscope_bringup.bag import typestore  # noqa: PLC0415

    out = tmp_path / "active"
    assert cli.main(["sim", "--policy", "active", "--actions", "2", "--rate", "2", "--out", str(out)]) == 0
    results = json.loads((out / "results.json").read_text())
    assert len(results["actions"]) == 2
    assert results["live_equals_offline"] is True
    log = (out / "sim.log").read_text()
    assert "the planner's" not in log, log[-2000:]
    with AnyReader([out / "bag"], default_typestore=typestore()) as reader:
        conn = next(c for c in reader.connections if c.topic == "/multiscope/next_poke")
        recs = [reader.deserialize(raw, conn.msgtype) for _, _, raw in reader.messages(connections=[conn])]
        conn = next(c for c in reader.connections if c.topic == "/multiscope/poke")
        pokes = [reader.deserialize(raw, conn.msgtype) for _, _, raw in reader.messages(connections=[conn])]
    assert len(recs) == 3 and all(r.header.frame_id == "panda_1_grasptarget" for r in recs)

    def ns(t: Any) -> int:
        return int(t.sec) * 10**9 + int(t.nanosec)

    assert ns(recs[0].header.stamp) < ns(pokes[0].start)  # the first poke's recommendation came before it
    # which point of the probe's tip leads: no preference before a touch, then a unit direction (probe EE frame)
    leads = [(r.probe_lead.x, r.probe_lead.y, r.probe_lead.z) for r in recs]
    assert leads[0] == (0.0, 0.0, 0.0) and all(abs(sum(v * v for v in lead) - 1.0) < 1e-9 for lead in leads[1:])
    assert "poke 1: along the estimator's recommended line" in log
    first = recs[0]
    assert len(first.ranked_points) == len(first.ranked_approaches) == len(first.ranked_information) > 1
    assert first.expected_information == first.ranked_information[0] > 0.0  # the recommendation heads the ranking
    assert abs(sum(v**2 for v in (first.approach.x, first.approach.y, first.approach.z)) - 1.0) < 1e-9
