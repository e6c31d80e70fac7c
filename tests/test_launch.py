"""The franka_duo launch file, evaluated against stand-ins for ``launch``/``launch_ros`` (not in the PyPI wheels).

The stand-ins record what the file asks for; the test checks that every node it starts is an installed executable,
that its parameter names are parameters the nodes declare, and that the remaps default to the estimator's own topics.
"""

from __future__ import annotations

import importlib.util
import sys
import types
from pathlib import Path
from typing import Any

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
LAUNCH = ROOT / "src" / "multiscope_bringup" / "launch" / "franka_duo.launch.py"


class _Recorded:
    def __init__(self, *args: Any, **kwargs: Any) -> None:
        self.args, self.kwargs = args, kwargs


class _Config:
    def __init__(self, name: str) -> None:
        self.name = name


def _resolve(value: Any, config: dict[str, Any]) -> Any:
    """Evaluate a substitution (a LaunchConfiguration or a list of strings and configurations) like launch does."""
    if isinstance(value, _Config):
        return _resolve(config[value.name], config)
    if isinstance(value, list):
        return "".join(str(_resolve(v, config)) for v in value)
    return value


@pytest.fixture
def description(monkeypatch: pytest.MonkeyPatch) -> Any:
    stubs = {
        "launch": {"LaunchDescription": _Recorded},
        "launch.actions": {"DeclareLaunchArgument": _Recorded},
        "launch.conditions": {"IfCondition": _Recorded},
        "launch.substitutions": {"LaunchConfiguration": _Config},
        "launch_ros.actions": {"Node": _Recorded},
        "ament_index_python.packages": {
            "get_package_share_directory": lambda pkg: str(ROOT / "install" / pkg / "share" / pkg)
        },
    }
    for name, attrs in stubs.items():
        mod = types.ModuleType(name)
        for k, v in attrs.items():
            setattr(mod, k, v)
        monkeypatch.setitem(sys.modules, name, mod)
    spec = importlib.util.spec_from_file_location("franka_duo_launch", LAUNCH)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.generate_launch_description()


def test_launch_starts_installed_nodes_with_their_own_parameters(description: Any) -> None:
    entities = description.args[0]
    declared = {e.args[0]: e.kwargs["default_value"] for e in entities if "package" not in e.kwargs}
    config: dict[str, Any] = dict(declared)
    nodes = [e for e in entities if "package" in e.kwargs]
    assert {n.kwargs["executable"] for n in nodes} == {"estimator_node", "calibration_node", "recorder_node"}
    for node in nodes:
        pkg, exe = node.kwargs["package"], node.kwargs["executable"]
        assert (ROOT / "install" / pkg / "lib" / pkg / exe).exists(), f"{pkg}/{exe} is not installed"
    estimator = next(n for n in nodes if n.kwargs["executable"] == "estimator_node")
    params_file = Path(_resolve(declared["params_file"], config))
    assert params_file.exists()  # installed into share/ by setup.py
    doc = yaml.safe_load(params_file.read_text())
    params = {**doc["/**"]["ros__parameters"], **doc["/**/multiscope_estimator"]["ros__parameters"]}
    node_dir = ROOT / "src/multiscope_estimator/multiscope_estimator/node"
    cell = (node_dir / "cell.py").read_text()  # the cell's parameters, declared by every node of the cell
    source = "".join(f.read_text() for f in sorted(node_dir.glob("estimator*.py"))) + cell  # the node and its parts
    for name in [*params, *estimator.kwargs["parameters"][1]]:
        assert f'd("{name}"' in source, f"estimator_node declares no parameter {name!r}"
    calibration = cell + (ROOT / "src/calibration/multiscope_calibration/node.py").read_text()
    for name in {**doc["/**"]["ros__parameters"], **doc["/**/multiscope_calibration"]["ros__parameters"]}:
        assert f'd("{name}"' in calibration, f"calibration_node declares no parameter {name!r}"
    # with the default arguments every remap is the identity onto the file's own topic templates
    for arm_key, (src, dst) in zip(
        ["tool_arm", "tool_arm", "probe_arm", "probe_arm"], estimator.kwargs["remappings"], strict=True
    ):
        assert _resolve(src, config) == _resolve(dst, config)
        arm = config[arm_key]
        assert _resolve(src, config) in {
            params["joint_state_topic"].format(arm=arm),
            params["wrench_topic"].format(arm=arm),
        }


def test_foxglove_layout_shows_what_the_nodes_publish() -> None:
    """The committed Foxglove layout parses and every topic it names is one the nodes publish (in the sim cell)."""
    import json  # noqa: PLC0415
    import re  # noqa: PLC0415

    layout = json.loads((ROOT / "src/multiscope_bringup/config/foxglove_layout.json").read_text())
    panel = layout["configById"]["3D!multiscope"]
    assert panel["followTf"] == "world"
    assert {"/multiscope/markers", "/multiscope/tool/particle_poses", "/multiscope/probe/particle_poses"} <= set(
        panel["topics"]
    )
    text = json.dumps(layout)
    named = set(re.findall(r'"(/[a-z_0-9/]+?)(?:\.[a-z_.]+)?"', text)) - {"/move_base_simple/goal", "/clicked_point",
                                                                          "/initialpose"}  # fmt: skip
    sources = "".join(
        (ROOT / "src" / f).read_text()
        for f in (
            "multiscope_estimator/multiscope_estimator/node/estimator_node.py",
            "multiscope_estimator/multiscope_estimator/node/result_outputs.py",
            "multiscope_estimator/multiscope_estimator/node/cell.py",
            "panda_sim_bridge/panda_sim_bridge/sim_node.py",
            "panda_sim_bridge/panda_sim_bridge/sim_setup.py",
        )
    )
    for topic in named:
        generic = re.sub(r"^/panda_[12]/", "{arm}/", topic).replace("/multiscope/tool/", "multiscope/{o}/")
        generic = generic.replace("/multiscope/probe/", "multiscope/{o}/").lstrip("/")
        assert generic in sources or f'"{topic}"' in sources or f"/{{a}}/{topic.split('/', 2)[-1]}" in sources, topic
