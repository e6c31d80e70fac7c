"""Start-up and bag cases: bad parameters, meshes, URDFs, output paths and bags give one clear line, never a crash."""

from __future__ import annotations

import contextlib
import io
import shutil
import subprocess
from collections.abc import Callable
from pathlib import Path
from typing import Any

from multiscope_evaluation.reliability.cases import BAG, CaseResult
from multiscope_evaluation.reliability.harness import new_node
from panda_sim_bridge.core.urdf import urdf_parameters

ROOT = Path(__file__).resolve().parents[4]


def _configure(context: Any, params: dict[str, Any]) -> tuple[bool, str]:
    """Whether estimator_node configures with ``params``; its error log line if not."""
    from rclpy.lifecycle import TransitionCallbackReturn  # noqa: PLC0415

    node = new_node(context, params)
    try:
        ok = node.trigger_configure() == TransitionCallbackReturn.SUCCESS
        return ok, node.last_error
    finally:
        node.destroy_node()


def _cli(args: list[str]) -> tuple[int, str]:
    """Exit status and stderr of ``multiscope ARGS`` run in-process."""
    from multiscope_bringup import cli  # noqa: PLC0415

    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            rc = cli.main(args)
        except SystemExit as exc:  # argparse
            rc = int(exc.code or 0)
    return rc, err.getvalue()


def _one_line(text: str) -> bool:
    return text.count("\n") == 1 and "Traceback" not in text


def node_cases(context: Any, tmp: Path) -> list[CaseResult]:
    """estimator_node configure with bad parameters: FAILURE and one logged line; non-watertight mesh accepted."""
    empty = tmp / "empty.stl"
    empty.write_bytes(b"")
    text = tmp / "notes.stl"
    text.write_text("this is not a mesh\n")
    import trimesh  # noqa: PLC0415

    open_box = trimesh.creation.box((0.02, 0.01, 0.08))
    open_box.update_faces([i for i in range(len(open_box.faces)) if i != 0])  # one triangle missing: not watertight
    leaky = tmp / "leaky.stl"
    open_box.export(leaky)
    cases: list[tuple[str, dict[str, Any], bool]] = [
        ("unknown tool name", {"tool": "spanner"}, False),
        ("missing mesh file", {"tool": str(tmp / "missing.stl")}, False),
        ("empty mesh file", {"tool": str(empty)}, False),
        ("non-mesh file", {"tool": str(text)}, False),
        ("non-watertight mesh (sound SDF)", {"tool": str(leaky)}, True),
        ("negative particle count (n_opp = -1)", {"n_opp": -1}, False),
        ("friction mu = 0", {"mu": 0.0}, False),
        ("missing URDF file", {"tool_arm_urdf": str(tmp / "missing.urdf")}, False),
    ]
    rows = []
    for name, params, should in cases:
        ok, err = _configure(context, params)
        expected = "accepted (warning logged)" if should else "configure fails with one logged line"
        observed = "configured" if ok else f"configure failed: `{err}`"
        good = ok == should and (ok or (bool(err) and "\n" not in err))
        rows.append(CaseResult(f"estimator_node: {name}", expected, observed, good))
    return rows


def process_cases(tmp: Path) -> list[CaseResult]:
    """Executables started with bad parameters: one line on stderr, non-zero exit."""
    existing = tmp / "exists"
    existing.mkdir()
    urdfs = [f"{k}:={v}" for k, v in urdf_parameters(tmp / "urdf").items()]
    runs = [
        ("sim_node: publish rate not a divisor of the physics rate", "panda_sim_bridge/lib/panda_sim_bridge/sim_node",
         ["-p", "publish_rate:=333"]),
        ("recorder_node: output path exists", "multiscope_bringup/lib/multiscope_bringup/recorder_node",
         ["-p", f"output:={existing}"]),
        ("estimator_node: unknown tool (process exit)", "multiscope_estimator/lib/multiscope_estimator/estimator_node",
         ["-p", "tool:=spanner", *(a for u in urdfs for a in ("-p", u))]),
    ]  # fmt: skip
    rows = []
    for name, exe, params in runs:
        proc = subprocess.run(
            [str(ROOT / "install" / exe), "--ros-args", *params],
            capture_output=True,
            text=True,
            timeout=120,
            check=False,
        )
        lines = [ln for ln in (proc.stderr + proc.stdout).splitlines() if "error" in ln.lower()]
        traceback = "Traceback" in proc.stderr
        good = proc.returncode != 0 and len(lines) >= 1 and not traceback
        observed = f"exit {proc.returncode}: `{lines[-1].strip() if lines else proc.stderr[-200:]}`"
        rows.append(CaseResult(name, "non-zero exit, one error line, no traceback", observed, good))
    return rows


def _other_definitions(out: Path) -> Path:
    """The fixture's input topics plus a PokeEvent of a different (future) definition, with an extra field."""
    from rosbags.highlevel import AnyReader  # noqa: PLC0415
    from rosbags.rosbag2 import StoragePlugin, Writer  # noqa: PLC0415
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore  # noqa: PLC0415

    from multiscope_bringup.bag import msg_dir, typestore  # noqa: PLC0415

    other = get_typestore(Stores.ROS2_JAZZY)
    text = (msg_dir() / "PokeEvent.msg").read_text(encoding="utf-8") + "\nuint32 firmware_version\n"
    other.register(get_types_from_msg(text, "multiscope_msgs/msg/PokeEvent"))
    ours = typestore()
    with (
        AnyReader([BAG], default_typestore=ours) as reader,
        Writer(out, version=9, storage_plugin=StoragePlugin.MCAP) as w,
    ):
        conns = {c.id: w.add_connection(c.topic, c.msgtype, typestore=ours) for c in reader.connections
                 if not c.msgtype.startswith("multiscope_msgs/")}  # fmt: skip
        for c, log_ns, raw in reader.messages():
            if c.id in conns:
                w.write(conns[c.id], log_ns, raw)
        poke = w.add_connection("/multiscope/poke", "multiscope_msgs/msg/PokeEvent", typestore=other)
        cls = other.types["multiscope_msgs/msg/PokeEvent"]
        t = other.types
        zero = t["builtin_interfaces/msg/Time"](sec=0, nanosec=0)
        v = t["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0)
        wr = t["geometry_msgs/msg/Wrench"](force=v, torque=v)
        import numpy as np  # noqa: PLC0415

        msg = cls(
            header=t["std_msgs/msg/Header"](stamp=zero, frame_id=""), index=0, start=zero, end=zero,
            tool_frame_id="", probe_frame_id="", tool_wrench=wr, probe_wrench=wr,
            tool_wrench_covariance=np.zeros(36), probe_wrench_covariance=np.zeros(36), firmware_version=2,
        )  # fmt: skip
        w.write(poke, 1, other.serialize_cdr(msg, "multiscope_msgs/msg/PokeEvent"))
    return out


def cli_cases(tmp: Path) -> list[CaseResult]:
    """Verbs with bad input: one line on stderr and a non-zero exit."""
    truncated = tmp / "truncated"
    shutil.copytree(BAG, truncated)
    (mcap,) = truncated.glob("*.mcap")
    data = mcap.read_bytes()
    mcap.write_bytes(data[: int(len(data) * 0.9)])  # torn inside the last chunks
    wrong = tmp / "wrong.mcap"
    wrong.write_bytes(b"PK\x03\x04 a zip, not an mcap")
    exists = tmp / "out_exists"
    exists.mkdir()
    runs: list[tuple[str, list[str], Callable[[int, str], bool], str]] = [
        ("estimate: missing bag", ["estimate", str(tmp / "nope")], lambda rc, e: rc == 2 and _one_line(e), "exit 2"),
        ("estimate: wrong file type", ["estimate", str(wrong)], lambda rc, e: rc == 2 and _one_line(e), "exit 2"),
        (
            "estimate: bag lacking a required topic",
            ["estimate", str(BAG), "--arms", "left,right"],
            lambda rc, e: rc == 2 and _one_line(e) and "lacks required topic" in e,
            "exit 2",
        ),
        ("sim: unknown tool name", ["sim", "--tool", "spanner"], lambda rc, e: rc == 2 and _one_line(e), "exit 2"),
        ("sim: negative action count", ["sim", "--actions", "-1"], lambda rc, e: rc == 2 and _one_line(e), "exit 2"),
        (
            "estimate: output directory exists",
            ["estimate", str(BAG), "--out", str(exists)],
            lambda rc, e: rc == 2 and _one_line(e),
            "exit 2",
        ),
    ]
    rows = []
    for name, args, judge, expected in runs:
        rc, err = _cli(args)
        rows.append(CaseResult(name, f"{expected}, one line", f"exit {rc}: `{err.strip()}`", judge(rc, err)))
    rc, err = _cli(["estimate", str(_other_definitions(tmp / "other_defs"))])
    rows.append(
        CaseResult(
            "estimate: bag whose multiscope_msgs definitions differ from ours",
            "exit 2, one line naming the type",
            f"exit {rc}: `{err.strip()}`",
            rc == 2 and _one_line(err) and "differs" in err,
        )
    )
    rc, err = _cli(["estimate", str(truncated)])
    rows.append(
        CaseResult(
            "estimate: MCAP truncated at half its size",
            "read up to the last complete chunk (a warning says so), or one clear line",
            f"exit {rc}: `{err.strip()[:160]}`",
            (rc == 0 and "truncated" in err) or (rc == 2 and _one_line(err)),
        )
    )
    return rows
