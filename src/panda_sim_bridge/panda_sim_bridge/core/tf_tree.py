"""The TF tree of an arm from its URDF and joint positions, as robot_state_publisher publishes it.

One transform per URDF joint, parent link -> child link: movable joints change with the joint state (``/tf``),
fixed ones never do (``/tf_static``). The tree's shape comes from the URDF's joints; the poses from Pinocchio's
forward kinematics of every link frame (the one FK of this workspace), not from hand-written joint maths.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Edge:
    """A URDF joint as a TF edge: parent link, child link, whether it moves."""

    parent: str
    child: str
    moving: bool


class ArmTree:
    """``parent_T_child`` of every URDF joint for joint positions in the model's order (Pinocchio's ``names``)."""

    def __init__(self, urdf_text: str) -> None:
        self.model = pin.buildModelFromXML(urdf_text)
        self.data = self.model.createData()
        self.joint_names = [str(n) for n in list(self.model.names)[1:]]
        robot = ET.fromstring(urdf_text)
        self.edges = [_edge(j) for j in robot.iter("joint")]
        children = {e.child for e in self.edges}
        roots = [str(link.get("name")) for link in robot.iter("link") if link.get("name") not in children]
        self.root = roots[0]  # the URDF's root link: the arm's base frame
        self._ids = {e: (self.model.getFrameId(e.parent), self.model.getFrameId(e.child)) for e in self.edges}

    def transforms(self, q: Array, moving: bool) -> list[tuple[Edge, Array]]:
        """(edge, (4, 4) parent_T_child) of the moving (or the fixed) edges at joint positions ``q``."""
        pin.framesForwardKinematics(self.model, self.data, np.asarray(q, dtype=np.float64))
        out = []
        for edge in self.edges:
            if edge.moving != moving:
                continue
            parent, child = self._ids[edge]
            rel = self.data.oMf[parent].inverse() * self.data.oMf[child]
            out.append((edge, np.asarray(rel.homogeneous, dtype=np.float64)))
        return out


def _edge(joint: ET.Element) -> Edge:
    parent, child = joint.find("parent"), joint.find("child")
    if parent is None or child is None:
        raise ValueError(f"URDF joint {joint.get('name')!r} lacks a parent or a child link")
    return Edge(str(parent.get("link")), str(child.get("link")), joint.get("type") != "fixed")
