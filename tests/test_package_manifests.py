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
    {"multiscope_msgs", "tf2_msgs"},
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
