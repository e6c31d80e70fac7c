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


KNOWN_BAD = pytest.mark.xfail(
    strict=True,
    reason="a known limit, left by issue 13 (resolved): at the prior centre the probe ends worse than its no-data "
    "baseline (it only touches with its tip, so its rotation about the tip is unobservable: panda_sim_bridge's "
    "observability); strict: the day this passes it fails, and the mark goes (the noisy hex key's tool went at "
    "411aefd: 0.46 x its baseline, its probe with the polish's wider starts at b78e70d)",
)
FLAT_NOISY = pytest.mark.xfail(
    strict=True,
    reason="a known limit, left by issue 13 (resolved): the polish reads the 5 % wrench offset off the pokes "
    "(RefineConfig.estimate_line_rel, 0.05 here) and is accepted, but on this draw its answer sits in a flat valley "
    "2.1 mm off (tool 0.92 x its baseline, probe 1.8 x) where the truth explains the pokes no better (cost 4.86 "
    "against 4.77); on ten noisy hex-key sims (seeds 1000-1009) the same setting took the tool from 0.25 to 0.09 cm. "
    "Since RefineConfig.noise_allowance (the search bound raised by the cost the offset explains) no wider search "
    "runs here, and the tool ends 2.8 mm off (1.25 x), the probe 2.0 mm (1.22 x); "
    "strict: the day this passes it fails, and the mark goes",
)


@pytest.mark.parametrize(
    ("name", "obj"),
    [
        ("wrench_5pokes", "tool"),
        pytest.param("hex_key_5pokes_noise5", "tool", marks=FLAT_NOISY),
        pytest.param("wrench_5pokes", "probe", marks=KNOWN_BAD),
        pytest.param("hex_key_5pokes_noise5", "probe", marks=FLAT_NOISY),
    ],
)
def test_offline_estimate_beats_the_prior(name: str, obj: str) -> None:
    """The final estimate within 0.6 x the no-data baseline (a do-nothing estimator scores 1.0 x)."""
    errors, baseline = _errors_and_baseline(name)
    assert errors[obj] <= 0.6 * baseline[obj], (errors, baseline)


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
