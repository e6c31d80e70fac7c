"""Bag fixtures: offline estimation against the no-data baseline; an independent reader (mcap) decodes them."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from multiscope_bringup.bag import BagError
from multiscope_bringup.bag_cell import BagCell
from multiscope_bringup.offline import estimate_bag
from multiscope_estimator.core.pipeline import PipelineConfig

BAGS = Path(__file__).resolve().parents[1] / "bags"
FIXTURES = {"wrench_5pokes": "wrench", "hex_key_5pokes_noise5": "hex_key"}  # both made at truth [0, 0, 0]


def _errors_and_baseline(name: str) -> tuple[dict[str, float], dict[str, float]]:
    """Final translation errors (m) of the offline estimate and of the no-data baseline (same seed, same prior)."""
    from multiscope_estimator.core.filter.multiscope import MultiScope  # noqa: PLC0415
    from multiscope_estimator.core.geometry.objects import load_object  # noqa: PLC0415

    cfg = PipelineConfig(seed=0)
    res = estimate_bag(BAGS / name, FIXTURES[name], "probe", config=cfg)
    assert len(res.results) == 5
    assert not res.rejected
    prior = MultiScope(load_object(FIXTURES[name]), load_object("probe"), cfg.filter, np.random.default_rng(cfg.seed))
    errors, baseline = {}, {}
    for i, (obj, est) in enumerate((("tool", res.results[-1].tool), ("probe", res.results[-1].probe))):
        errors[obj] = float(np.linalg.norm(est.mean[:2] - res.ground_truth[obj][:2]))
        baseline[obj] = float(np.linalg.norm(prior.prior_means[i][:2] - res.ground_truth[obj][:2]))
    return errors, baseline


# Each fixture's final error, measured at 03ccbd8 (seed 0; the estimates bit-identical to 9e152f9's), and its
# bound: the measured figure with a 25 % margin for other machines' arithmetic, and where the no-data baseline is
# the stricter also a share of it. Both fixtures have the truth at the prior's centre, where the baseline (the
# prior particles' mean) is itself within 1-9 mm of the truth.
LIMITS = [
    # wrench, noiseless: tool 0.098 mm against a 9.25 mm baseline (0.011 x)
    ("wrench_5pokes", "tool", 1.25 * 0.098e-3, 0.02),
    # the documented limit: the probe touches with its tip only, so its rotation about the tip is unobservable
    # (panda_sim_bridge's observability): 2.76 mm against a 1.19 mm baseline at the prior's centre
    ("wrench_5pokes", "probe", 1.25 * 2.76e-3, None),
    # the documented limit of the noisy hex key (5 % wrench offset per poke): the polish reads the offset off the
    # pokes (0.05, RefineConfig.estimate_line_rel) and ends in a flat valley where the truth explains the pokes no
    # better; on ten noisy hex-key sims (seeds 1000-1009) the same setting took the tool from 0.25 to 0.09 cm.
    # Tool 2.81 mm (1.25 x its 2.24 mm baseline), probe 2.05 mm (1.22 x its 1.68 mm)
    ("hex_key_5pokes_noise5", "tool", 1.25 * 2.81e-3, None),
    ("hex_key_5pokes_noise5", "probe", 1.25 * 2.05e-3, None),
]


@pytest.mark.parametrize(("name", "obj", "bound_m", "baseline_share"), LIMITS)
def test_offline_estimate_of_each_fixture_holds_its_measured_bound(
    name: str, obj: str, bound_m: float, baseline_share: float | None
) -> None:
    """The final estimate within its measured bound, and within a share of the no-data baseline where stricter."""
    errors, baseline = _errors_and_baseline(name)
    assert errors[obj] <= bound_m, (errors, baseline)
    if baseline_share is not None:
        assert errors[obj] <= baseline_share * baseline[obj], (errors, baseline)


@pytest.mark.parametrize("name", sorted(FIXTURES))
def test_fixture_decodes_without_ros(name: str) -> None:
    meta = yaml.safe_load((BAGS / name / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert meta["version"] == 9
    assert meta["storage_identifier"] == "mcap"
    (mcap_file,) = (BAGS / name).glob("*.mcap")
    assert mcap_file.stat().st_size < 5e6
    topics: dict[str, int] = {}
    with mcap_file.open("rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _, channel, _, msg in reader.iter_decoded_messages():
            topics[channel.topic] = topics.get(channel.topic, 0) + 1
            if channel.topic == "/multiscope/tool/particles":
                assert msg.header.frame_id == "panda_1_grasptarget"
                assert abs(sum(p.weight for p in msg.particles) - 1.0) < 1e-9
    assert topics["/multiscope/tool/particles"] == 5
    counted = {t["topic_metadata"]["name"]: t["message_count"] for t in meta["topics_with_message_count"]}
    assert counted == topics


def test_bag_missing_topic_is_a_clear_error(tmp_path: Path) -> None:
    with pytest.raises(BagError, match="lacks required topic"):
        estimate_bag(BAGS / "wrench_5pokes", "wrench", "probe", BagCell(arms=("left", "right")))


def test_report_renders_from_a_fixture(tmp_path: Path) -> None:
    import shutil  # noqa: PLC0415

    from multiscope_bringup import cli  # noqa: PLC0415

    shutil.copytree(BAGS / "wrench_5pokes", tmp_path / "run" / "bag")
    assert cli.main(["report", str(tmp_path / "run")]) == 0
    png = (tmp_path / "run" / "report.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    assert len(png) > 20_000
    assert cli.main(["report", str(tmp_path / "nothing")]) == 2


def _as_real_driver_bag(out: Path) -> None:
    """The wrench fixture as franka_ros2 would record it on a cell with arms ``left`` and ``right``.

    Arm-only ``measured_joint_states`` (7 joints), the state broadcaster's wrench topic, the bases on ``/tf_static``
    (the probe arm's through an intermediate ``table`` frame), and none of the simulator's or the estimator's topics.
    """
    from rosbags.highlevel import AnyReader  # noqa: PLC0415

    from multiscope_bringup.bag import LATCHED_QOS, BagRecorder, Messages, typestore  # noqa: PLC0415
    from multiscope_estimator.node.cell import WRENCH_TOPIC  # noqa: PLC0415

    rename = {"panda_1": "left", "panda_2": "right"}
    store = typestore()
    with AnyReader([BAGS / "wrench_5pokes"], default_typestore=store) as reader, BagRecorder(out, store) as rec:
        m = Messages(rec.store)
        tf = rec.store.types["tf2_msgs/msg/TFMessage"]
        ts = rec.store.types["geometry_msgs/msg/TransformStamped"]

        def edge(parent: str, child: str, xyz: tuple[float, float, float], yaw: float) -> object:
            pose = m.pose_stamped(0, parent, np.array([[np.cos(yaw), -np.sin(yaw), 0, xyz[0]],
                                                       [np.sin(yaw), np.cos(yaw), 0, xyz[1]],
                                                       [0, 0, 1, xyz[2]], [0, 0, 0, 1]]))  # fmt: skip
            tr = rec.store.types["geometry_msgs/msg/Transform"](
                translation=rec.store.types["geometry_msgs/msg/Vector3"](
                    x=pose.pose.position.x, y=pose.pose.position.y, z=pose.pose.position.z
                ),
                rotation=pose.pose.orientation,
            )
            return ts(header=m.header(0, parent), child_frame_id=child, transform=tr)

        statics = [
            edge("world", "left_link0", (0.0, 0.0, 0.0), 0.0),
            edge("world", "table", (0.5, 0.0, 0.0), 0.0),
            edge("table", "right_link0", (0.5, 0.0, 0.0), np.pi),
        ]
        rec.write("/tf_static", tf(transforms=statics), 0, LATCHED_QOS)
        wanted = {f"/{a}/joint_states" for a in rename} | {"/" + WRENCH_TOPIC.format(arm=a) for a in rename}
        conns = [c for c in reader.connections if c.topic in wanted]
        for conn, t_ns, raw in reader.messages(connections=conns):
            msg = reader.deserialize(raw, conn.msgtype)
            arm = conn.topic.split("/")[1]
            new = rename[arm]
            if conn.topic.endswith("joint_states"):
                names = [n.replace(arm, new) for n in msg.name[:7]]
                short = m.joint_state(0, names, msg.position[:7], msg.velocity[:7], msg.effort[:7])
                short.header = msg.header
                rec.write(f"/{new}/franka_robot_state_broadcaster/measured_joint_states", short, t_ns)
            else:
                msg.header.frame_id = msg.header.frame_id.replace(arm, new)
                rec.write("/" + WRENCH_TOPIC.format(arm=new), msg, t_ns)


def test_a_real_driver_bag_is_estimated_offline(tmp_path: Path) -> None:
    """A real drivers' bag, the cell's parameter file and URDFs: the fixture's estimates, bases from /tf_static."""
    from multiscope_bringup import cli  # noqa: PLC0415
    from panda_sim_bridge.core.urdf import urdf_parameters  # noqa: PLC0415

    _as_real_driver_bag(tmp_path / "real")
    params = {
        "tool_arm": "left",
        "probe_arm": "right",
        "joint_state_topic": "{arm}/franka_robot_state_broadcaster/measured_joint_states",
        **urdf_parameters(tmp_path / "urdf", ("left", "right")),
    }
    (tmp_path / "cell.yaml").write_text(yaml.safe_dump({"/**": {"ros__parameters": params}}))
    argv = ["estimate", str(tmp_path / "real"), "--params", str(tmp_path / "cell.yaml"), "--out", str(tmp_path / "e")]
    assert cli.main(argv) == 0
    import json  # noqa: PLC0415

    real = json.loads((tmp_path / "e" / "results.json").read_text())
    sim = estimate_bag(BAGS / "wrench_5pokes", "wrench", "probe", config=PipelineConfig(seed=0))
    assert len(real["actions"]) == len(sim.results) == 5
    for a, r in zip(real["actions"], sim.results, strict=True):
        np.testing.assert_allclose(a["tool"], r.tool.mean, atol=1e-9)
        np.testing.assert_allclose(a["probe"], r.probe.mean, atol=1e-9)
    # without the bases on /tf_static (and none given) the bag is refused in one line
    assert cli.main(["estimate", str(tmp_path / "real"), "--params", str(tmp_path / "cell.yaml"), "--world-frame",
                     "map"]) == 2  # fmt: skip


def test_the_parameter_files_estimator_section_sets_objects_detector_and_filter(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """``estimate --params``: the estimator's own section (any of its names) is read as the live node reads it.

    The same drivers' bag and cell as above. An onset force above every poke's force finds no poke (the detector's
    settings are read); ``tool: hex_key`` names the tool the estimate reports (the objects are read); a key the node
    does not declare is refused in one line, exit 2 (it was silently ignored before).
    """
    from multiscope_bringup import cli  # noqa: PLC0415
    from panda_sim_bridge.core.urdf import urdf_parameters  # noqa: PLC0415

    _as_real_driver_bag(tmp_path / "real")
    cell = {
        "tool_arm": "left",
        "probe_arm": "right",
        "joint_state_topic": "{arm}/franka_robot_state_broadcaster/measured_joint_states",
        **urdf_parameters(tmp_path / "urdf", ("left", "right")),
    }

    def estimate(section: str, values: dict[str, object], out: str) -> int:
        path = tmp_path / f"{out}.yaml"
        path.write_text(yaml.safe_dump({"/**": {"ros__parameters": cell}, section: {"ros__parameters": values}}))
        return cli.main(["estimate", str(tmp_path / "real"), "--params", str(path), "--out", str(tmp_path / out)])

    assert estimate("/**/multiscope_estimator", {"onset_force": 50.0}, "deaf") == 1
    assert "no poke detected" in capsys.readouterr().err
    assert estimate("/multiscope_estimator", {"tool": "hex_key", "n_opp": 20}, "hex") == 0
    import json  # noqa: PLC0415

    assert json.loads((tmp_path / "hex" / "results.json").read_text())["tool"]["name"] == "hex_key"
    capsys.readouterr()
    assert estimate("/**/multiscope_estimator", {"onset_forse": 5.0}, "typo") == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "onset_forse" in err[0], err
