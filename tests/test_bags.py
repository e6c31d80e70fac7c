"""Bag fixtures: offline estimation against the no-data baseline; an independent reader (mcap) decodes them."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from multiscope_bringup.offline import BagError, estimate_bag
from multiscope_estimator.core.pipeline import PipelineConfig

BAGS = Path(__file__).resolve().parents[1] / "bags"
FIXTURES = {"wrench_5pokes": "wrench", "hex_key_5pokes_noise5": "hex_key"}  # both made at truth [0, 0, 0]


def _errors_and_baseline(name: str) -> tuple[dict[str, float], dict[str, float]]:
    """Final translation errors (m) of the offline estimate and of the no-data baseline (same seed, same prior)."""
    from multiscope_estimator.core.multiscope import MultiScope  # noqa: PLC0415
    from multiscope_estimator.core.objects import load_object  # noqa: PLC0415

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
    reason="issue 13 (open): at the prior centre the probe ends worse than its no-data baseline (it always touches "
    "with its tip along its axis: a shift along the axis is unobservable), and the noisy hex key's pokes leave a null "
    "space; strict: the day this passes it fails, and the mark goes",
)


@pytest.mark.parametrize(
    ("name", "obj"),
    [
        ("wrench_5pokes", "tool"),
        pytest.param("hex_key_5pokes_noise5", "tool", marks=KNOWN_BAD),
        pytest.param("wrench_5pokes", "probe", marks=KNOWN_BAD),
        pytest.param("hex_key_5pokes_noise5", "probe", marks=KNOWN_BAD),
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
        estimate_bag(BAGS / "wrench_5pokes", "wrench", "probe", arms=("left", "right"))


def test_report_renders_from_a_fixture(tmp_path: Path) -> None:
    import shutil  # noqa: PLC0415

    from multiscope_bringup import cli  # noqa: PLC0415

    shutil.copytree(BAGS / "wrench_5pokes", tmp_path / "run" / "bag")
    assert cli.main(["report", str(tmp_path / "run")]) == 0
    png = (tmp_path / "run" / "report.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    assert len(png) > 20_000
    assert cli.main(["report", str(tmp_path / "nothing")]) == 2
