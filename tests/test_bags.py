"""Bag fixtures: offline estimation meets its bound; an independent reader (mcap + mcap-ros2-support) decodes them."""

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
# fixture -> (tool, translation bound for tool and probe in m); measured values are in bags/README.md
FIXTURES = {"wrench_5pokes": ("wrench", 0.01), "hex_key_5pokes_noise5": ("hex_key", 0.025)}


@pytest.mark.parametrize("name", sorted(FIXTURES))
def test_offline_estimation_meets_bound(name: str) -> None:
    tool, bound = FIXTURES[name]
    res = estimate_bag(BAGS / name, tool, "probe", config=PipelineConfig(seed=0))
    assert len(res.results) == 5
    assert not res.rejected
    for obj, est in (("tool", res.results[-1].tool), ("probe", res.results[-1].probe)):
        err = np.linalg.norm(est.mean[:2] - res.ground_truth[obj][:2])
        assert err < bound, (obj, err)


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
