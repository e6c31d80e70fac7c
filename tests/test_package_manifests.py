"""Every package.xml declares what its package imports (rosdep keys), and no package imports one above it."""

from __future__ import annotations

import ast
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src"
# Python module -> rosdep key. Keys of the pip-only libraries follow rosdep's python3-<name> convention; on this
# workspace's machines requirements.lock installs them (rosdep is not used there).
KEYS = {
    "numpy": "python3-numpy",
    "scipy": "python3-scipy",
    "numba": "python3-numba",
    "yaml": "python3-yaml",
    "matplotlib": "python3-matplotlib",
    "sklearn": "python3-sklearn",
    "trimesh": "python3-trimesh",
    "shapely": "python3-shapely",
    "igl": "python3-libigl",
    "fcl": "python3-fcl",
    "pybullet": "python3-pybullet",
    "pybullet_data": "python3-pybullet",
    "pybullet_utils": "python3-pybullet",
    "rosbags": "python3-rosbags",
    "mcap": "python3-mcap",
    "distributed": "python3-distributed",
    "tqdm": "python3-tqdm",
    "threadpoolctl": "python3-threadpoolctl",
}
PACKAGES = sorted(p.parent for p in SRC.glob("*/package.xml"))


def _imports(root: Path) -> set[str]:
    mods: set[str] = set()
    for f in root.rglob("*.py"):
        if "test" in f.relative_to(root).parts[:1] or f.name == "setup.py":
            continue
        for node in ast.walk(ast.parse(f.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                mods |= {a.name.split(".")[0] for a in node.names}
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                mods.add(node.module.split(".")[0])
    return mods - set(sys.stdlib_module_names) - {"__future__"}


def _manifest(root: Path) -> tuple[str, set[str]]:
    xml = ET.parse(root / "package.xml").getroot()
    tags = ("depend", "exec_depend", "build_depend", "buildtool_depend")
    return str(xml.findtext("name")), {str(e.text) for t in tags for e in xml.iter(t)}


def _owners() -> dict[str, str]:
    """Python module -> the ROS package of this workspace that ships it."""
    return {d.name: _manifest(root)[0] for root in PACKAGES for d in root.iterdir() if (d / "__init__.py").exists()}


@pytest.mark.parametrize("root", PACKAGES, ids=[p.name for p in PACKAGES])
def test_package_xml_declares_every_import(root: Path) -> None:
    name, declared = _manifest(root)
    own = {p.name for p in root.iterdir() if (p / "__init__.py").exists()}
    module_of = _owners()
    needed = {KEYS.get(m, module_of.get(m, m)) for m in _imports(root) - own}
    assert needed - declared == set(), f"{name}/package.xml lacks {sorted(needed - declared)}"


# the workspace's layers, lowest first: a package may import only packages of lower layers (and its own)
LAYERS = [
    {"multiscope_msgs", "tf2_msgs", "control_msgs"},
    {"multiscope_estimator"},
    {"panda_sim_bridge", "multiscope_calibration"},
    {"multiscope_bringup"},
    {"multiscope_evaluation"},
]


@pytest.mark.parametrize("root", PACKAGES, ids=[p.name for p in PACKAGES])
def test_no_package_imports_one_above_it(root: Path) -> None:
    """The estimator knows nothing of the simulator (it once took its default URDF from it: a hidden cycle)."""
    name, _ = _manifest(root)
    level = next(i for i, layer in enumerate(LAYERS) if name in layer)
    above = set().union(*LAYERS[level + 1 :])
    own = {p.name for p in root.iterdir() if (p / "__init__.py").exists()}
    module_of = _owners()
    imported = {module_of.get(m, m) for m in _imports(root) - own}
    assert not imported & above, f"{name} imports {sorted(imported & above)} from above it"


def test_tf2_msgs_fallback_has_the_standard_type_hash() -> None:
    """The workspace's TFMessage is the standard type: the same RIHS01 hash as ROS 2 Jazzy's tf2_msgs."""
    import json  # noqa: PLC0415

    from rosbags.typesys import Stores, get_typestore  # noqa: PLC0415

    built = SRC.parent / "install" / "tf2_msgs" / "share" / "tf2_msgs" / "msg" / "TFMessage.json"
    if not built.exists():  # a system ROS install provides tf2_msgs and the fallback is not built
        import tf2_msgs  # noqa: PLC0415, F401  (then it must be importable from there)

        return
    hashes = {h["type_name"]: h["hash_string"] for h in json.loads(built.read_text())["type_hashes"]}
    standard = get_typestore(Stores.ROS2_JAZZY).hash_rihs01("tf2_msgs/msg/TFMessage")
    assert hashes["tf2_msgs/msg/TFMessage"] == standard


@pytest.mark.parametrize("package", ["tf2_msgs", "control_msgs"])
def test_bootstrap_skips_the_fallback_where_another_prefix_has_it(tmp_path: Path, package: str) -> None:
    """A prefix with the package (a system ROS install) is found, the workspace's own install space is not."""
    import subprocess  # noqa: PLC0415

    bootstrap = (SRC.parent / "scripts" / "bootstrap.sh").read_text()
    start = bootstrap.index("provided_elsewhere() {")
    function = bootstrap[start : bootstrap.index("\n}\n", start) + 3]
    system = tmp_path / "opt_ros"
    (system / "share" / package).mkdir(parents=True)
    (system / "share" / package / "package.xml").write_text("<package/>")
    own = tmp_path / "ws" / "install" / package
    (own / "share" / package).mkdir(parents=True)
    (own / "share" / package / "package.xml").write_text("<package/>")

    def found(prefixes: str) -> bool:
        script = (
            f"ROOT={tmp_path / 'ws'}; VENV={tmp_path / 'venv'}; AMENT_PREFIX_PATH={prefixes}\n{function}\n"
            f"provided_elsewhere {package}"
        )
        return subprocess.run(["bash", "-c", script], check=False).returncode == 0

    assert found(f"{own}:{system}")
    assert not found(str(own))


@pytest.mark.parametrize("package", ["tf2_msgs", "control_msgs"])
def test_a_fallback_builds_nothing_where_another_prefix_has_it(tmp_path: Path, package: str) -> None:
    """A plain ``colcon build`` in a workspace that has the real package: the fallback's CMake returns before it
    generates anything (its configure would need rosidl otherwise), whatever the bootstrap did."""
    import os  # noqa: PLC0415
    import shutil  # noqa: PLC0415
    import subprocess  # noqa: PLC0415

    cmake = shutil.which("cmake")
    assert cmake, "cmake is what colcon builds the fallbacks with"
    system = tmp_path / "opt_ros"
    (system / "share" / package).mkdir(parents=True)
    (system / "share" / package / "package.xml").write_text("<package/>")
    install = tmp_path / "ws" / "install" / package
    env = {**os.environ, "AMENT_PREFIX_PATH": str(system), "CMAKE_PREFIX_PATH": ""}

    def configure(build: str) -> subprocess.CompletedProcess[str]:
        args = [cmake, "-S", str(SRC / package), "-B", str(tmp_path / build), f"-DCMAKE_INSTALL_PREFIX={install}"]
        return subprocess.run(args, env=env, capture_output=True, text=True, check=False, timeout=120)

    done = configure("provided")
    assert done.returncode == 0, done.stderr
    assert f"{package} is provided by {system}" in done.stdout
    assert not (tmp_path / "provided" / "rosidl_generator_py").exists()
    # the workspace's own install space does not count as another prefix: there the fallback is built
    env["AMENT_PREFIX_PATH"] = str(install)
    (install / "share" / package).mkdir(parents=True)
    (install / "share" / package / "package.xml").write_text("<package/>")
    assert "is provided by" not in configure("own").stdout


def test_control_msgs_fallback_has_the_standard_type_hashes() -> None:
    """The workspace's FollowJointTrajectory: rosidl's RIHS01 hashes of the built types equal rosbags' own
    computation from the definitions (two implementations of REP 2011's hash agree on the upstream text)."""
    import json  # noqa: PLC0415
    import re  # noqa: PLC0415

    from rosbags.typesys import Stores, get_types_from_msg, get_typestore  # noqa: PLC0415

    built = SRC.parent / "install" / "control_msgs" / "share" / "control_msgs" / "action" / "FollowJointTrajectory.json"
    if not built.exists():  # another prefix provides control_msgs and the fallback is not built
        from control_msgs.action import FollowJointTrajectory  # noqa: PLC0415, F401  (then it comes from there)

        return
    store = get_typestore(Stores.ROS2_JAZZY)
    here = SRC / "control_msgs"
    types = {}
    for name in ("JointTolerance", "JointComponentTolerance"):
        types.update(get_types_from_msg((here / "msg" / f"{name}.msg").read_text(), f"control_msgs/msg/{name}"))
    action = (here / "action" / "FollowJointTrajectory.action").read_text()
    qualified = re.sub(r"^(JointTolerance|JointComponentTolerance)", r"control_msgs/\1", action, flags=re.MULTILINE)
    for part, kind in zip(qualified.split("\n---\n"), ("Goal", "Result", "Feedback"), strict=True):
        types.update(get_types_from_msg(part, f"control_msgs/action/FollowJointTrajectory_{kind}"))
    store.register(types)
    hashes = {h["type_name"]: h["hash_string"] for h in json.loads(built.read_text())["type_hashes"]}
    for kind in ("Goal", "Result", "Feedback"):
        name = f"control_msgs/action/FollowJointTrajectory_{kind}"
        assert hashes[name] == store.hash_rihs01(name), name
