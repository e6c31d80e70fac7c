"""Load benchmark: two arms at 1 kHz (joint states + wrenches) for 60 s through estimator_node and recorder_node.

Processes: ``load_publisher`` (the fixture's motion and pokes, looped, deadline loop), ``estimator_node``,
``recorder_node``, and this process's own low-rate subscriber timing each PokeEvent -> pose latency. Measured: the
publisher's counts against the recorder's (zero loss expected) and the estimator's received counts; the estimator's
CPU from ``/proc``: the node's process is ingestion (its main thread: callbacks, pairing, FK, poke detection; other
threads: DDS and the thread waiting on the update), the MultiSCOPE updates run in its worker child process; resident
memory of both over time; latency per poke; the machine's busy CPU (``/proc/stat``) and the publisher's and the
recorder's shares of it, which say whether the latency is the update's own time or its wait for a saturated CPU.
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

from multiscope_bringup.processes import estimator_counts, estimator_longest_pause, start_node, stop_all
from multiscope_estimator.bench.provenance import provenance
from multiscope_evaluation.runner import progress
from panda_sim_bridge.core.urdf import urdf_parameters

TICK = os.sysconf("SC_CLK_TCK")


def _thread_cpu(pid: int, names: dict[int, str] | None = None) -> dict[int, float]:
    """CPU seconds (user + system) per thread id of ``pid``; each thread's name into ``names`` (tid -> comm)."""
    out = {}
    for task in Path(f"/proc/{pid}/task").iterdir():
        try:
            head, tail = (task / "stat").read_text().rsplit(")", 1)
        except OSError:
            continue
        fields = tail.split()
        out[int(task.name)] = (int(fields[11]) + int(fields[12])) / TICK
        if names is not None:
            names[int(task.name)] = head.split("(", 1)[1]
    return out


def _by_name(cpu: dict[int, float], names: dict[int, str], wall: float) -> dict[str, float]:
    """Cores per thread name, busiest first."""
    out: dict[str, float] = {}
    for tid, seconds in cpu.items():
        name = names.get(tid, "?")
        out[name] = out.get(name, 0.0) + seconds / wall
    return dict(sorted(out.items(), key=lambda kv: -kv[1]))


def _top(cores: dict[str, float], n: int = 3) -> str:
    return ", ".join(f"{name} {c:.2f}" for name, c in list(cores.items())[:n])


def _children(pid: int) -> list[int]:
    """Child process ids of ``pid`` (the MultiSCOPE worker process of the estimator)."""
    out: list[int] = []
    for task in Path(f"/proc/{pid}/task").iterdir():
        try:
            out += [int(c) for c in (task / "children").read_text().split()]
        except OSError:
            continue
    return out


def _process_cpu(pids: list[int]) -> float:
    return sum(sum(_thread_cpu(p).values()) for p in pids if Path(f"/proc/{p}").exists())


def _machine_cpu() -> tuple[float, float]:
    """Busy and elapsed CPU seconds of the whole machine, all cores together (``/proc/stat``; idle and iowait idle)."""
    ticks = [int(v) for v in Path("/proc/stat").read_text().split("\n", 1)[0].split()[1:]]
    total = sum(ticks[:8])  # user nice system idle iowait irq softirq steal (guest time is inside user)
    return (total - ticks[3] - ticks[4]) / TICK, total / TICK


def _rss_mb(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    return 0.0


READY_TIMEOUT_S = 60.0  # the estimator's start (model loading) on a slow machine, before the load begins
WRENCH_SUFFIX = "franka_robot_state_broadcaster/external_wrench_in_stiffness_frame"  # received counts say "wrench"


def run_load_benchmark(duration_s: float = 60.0, rate_hz: float = 1000.0) -> dict[str, Any]:
    """One load run: its measures (``run_load_benchmarks`` judges and writes them)."""
    import rclpy  # noqa: PLC0415
    from domain_coordinator import domain_id  # noqa: PLC0415
    from geometry_msgs.msg import PoseWithCovarianceStamped  # noqa: PLC0415
    from rclpy.executors import SingleThreadedExecutor  # noqa: PLC0415
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy  # noqa: PLC0415

    from multiscope_bringup.bag import BagError  # noqa: PLC0415
    from multiscope_msgs.msg import EstimatorStatus, PokeEvent  # noqa: PLC0415

    tmp = Path(tempfile.mkdtemp(prefix="multiscope-load-"))
    with domain_id() as did:
        env = {**os.environ, "ROS_DOMAIN_ID": str(did), "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
        ctx = rclpy.context.Context()
        rclpy.init(context=ctx, domain_id=int(did))
        node = rclpy.create_node("load_probe", context=ctx)
        arrivals: dict[str, list[float]] = {"poke": [], "tool": [], "probe": [], "status": []}
        latched = QoSProfile(
            depth=10, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL
        )

        def arrived(key: str) -> Any:
            return lambda _msg: arrivals[key].append(time.monotonic())

        for key, typ, topic, qos in (
            ("poke", PokeEvent, "/multiscope/poke", 10),
            ("tool", PoseWithCovarianceStamped, "/multiscope/tool/pose", latched),
            ("probe", PoseWithCovarianceStamped, "/multiscope/probe/pose", latched),
            ("status", EstimatorStatus, "/multiscope/status", 10),
        ):
            node.create_subscription(typ, topic, arrived(key), qos)
        executor = SingleThreadedExecutor(context=ctx)
        executor.add_node(node)
        spin = threading.Thread(target=executor.spin, daemon=True)
        spin.start()
        est = start_node(
            "multiscope_estimator/lib/multiscope_estimator/estimator_node",
            urdf_parameters(tmp / "urdf"),
            env,
            tmp / "estimator.log",
        )
        rec = start_node(
            "multiscope_bringup/lib/multiscope_bringup/recorder_node",
            {"output": str(tmp / "bag")},
            env,
            tmp / "rec.log",
        )
        # configured (models and SDF cache loaded) and active: its 1 Hz status arrives. A fixed 4 s wait measured
        # a node still loading on a busy VM (start RSS 100 MB low, the loading's CPU counted as ingestion)
        ready_by = time.monotonic() + READY_TIMEOUT_S
        while not arrivals["status"] and time.monotonic() < ready_by and est.poll() is None:
            time.sleep(0.2)
        if not arrivals["status"]:
            stop_all((est, rec), timeout_s=30)
            log = tmp / "estimator.log"
            raise RuntimeError(f"estimator_node not active within {READY_TIMEOUT_S:.0f} s (see {log})")
        time.sleep(2.0)  # discovery of the recorder and of the load publisher's topics
        kids = _children(est.pid)
        rss = [_rss_mb(est.pid) + sum(_rss_mb(k) for k in kids)]
        cpu0, wall0 = _thread_cpu(est.pid), time.monotonic()
        kid0, rec0, machine0 = _process_cpu(kids), _process_cpu([rec.pid]), _machine_cpu()
        pub = subprocess.Popen(
            [sys.executable, "-m", "multiscope_evaluation.reliability.load_publisher", "--duration", str(duration_s),
             "--rate-hz", str(rate_hz), "--counts", str(tmp / "sent.json")],
            env=env, stdout=(tmp / "pub.log").open("wb"), stderr=subprocess.STDOUT,
        )  # fmt: skip
        pub_cpu = 0.0  # sampled while it runs (its /proc entry goes when it exits): the last second is not counted
        with progress(range(0), f"load ({duration_s:.0f} s at {rate_hz:.0f} Hz)", unit="s") as bar:
            bar.total = int(duration_s)
            while pub.poll() is None:
                time.sleep(1.0)
                pub_cpu = max(pub_cpu, _process_cpu([pub.pid]))
                rss.append(_rss_mb(est.pid) + sum(_rss_mb(k) for k in kids))
                bar.update(1)
        thread_names: dict[int, str] = {}
        cpu1, wall1 = _thread_cpu(est.pid, thread_names), time.monotonic()
        kid1, rec1, machine1 = _process_cpu(kids), _process_cpu([rec.pid]), _machine_cpu()
        time.sleep(3.0)  # the last update
        stop_all((est, rec), timeout_s=30)
        executor.shutdown()
        spin.join(timeout=5)
        node.destroy_node()
        ctx.try_shutdown()
    if pub.returncode != 0:
        raise RuntimeError(f"load publisher failed, see {tmp / 'pub.log'}")
    sent = json.loads((tmp / "sent.json").read_text())
    from rosbags.highlevel import AnyReader  # noqa: PLC0415

    try:
        with AnyReader([tmp / "bag"]) as reader:
            recorded = {c.topic: c.msgcount for c in reader.connections}
    except Exception as err:
        raise BagError(f"recording unreadable: {err}") from err
    received, _ = estimator_counts(tmp / "estimator.log", tmp / "bag")
    wall = wall1 - wall0
    per_thread = {tid: cpu1.get(tid, 0.0) - cpu0.get(tid, 0.0) for tid in cpu1}
    main = per_thread.pop(est.pid, 0.0)
    n = min(len(arrivals["poke"]), len(arrivals["tool"]), len(arrivals["probe"]))
    lat = [max(arrivals["tool"][i], arrivals["probe"][i]) - arrivals["poke"][i] for i in range(n)]
    missed = len(arrivals["poke"]) - n  # a poke without a pose update is a latency miss, not a missing sample
    lost_rec = {t: c - recorded.get(t, 0) for t, c in sent["sent"].items()}
    lost_est = {t: c - received.get(t.lstrip("/").replace(WRENCH_SUFFIX, "wrench"), 0) for t, c in sent["sent"].items()}
    result = {
        **provenance(),
        "duration_s": duration_s,
        "rate_hz_per_topic": rate_hz,
        "publisher_wall_s": sent["wall_s"],
        # the publisher's schedule: its worst lateness and the ticks more than 10 ms late (each one of a burst)
        "publisher_max_late_s": sent["max_late_s"],
        "publisher_late_ticks": sent["late_ticks"],
        "sent": sent["sent"],
        "recorded": {t: recorded.get(t, 0) for t in sent["sent"]},
        "recorder_lost": lost_rec,
        "estimator_received": received,
        # the node's queues hold input_queue_depth (1000) messages a topic: 1 s at 1 kHz. A loss with a shorter
        # pause than that happened before them, in the middleware
        "estimator_longest_drain_pause_s": estimator_longest_pause(tmp / "estimator.log"),
        "estimator_cpu_cores": {
            "ingestion": (main + sum(per_thread.values())) / wall,  # the node's process: every thread
            "ingestion_main_thread": main / wall,
            "other_threads": sum(per_thread.values()) / wall,  # DDS, the thread waiting on the worker
            # by thread name (the middleware names its threads; Python's share the process name): where it goes
            "other_threads_by_name": _by_name(per_thread, thread_names, wall),
            "multiscope_worker_process": (kid1 - kid0) / wall,
        },
        "machine_cpu_cores": {  # is the machine saturated: what every process of the run took, beside the estimator
            "busy": (machine1[0] - machine0[0]) / wall,
            "cores": (machine1[1] - machine0[1]) / wall,
            "load_publisher": pub_cpu / wall,
            "recorder": (rec1 - rec0) / wall,
        },
        "estimator_rss_mb": {"start": rss[0], "max": max(rss), "end": rss[-1]},
        "estimator_lost": lost_est,
        "pokes_detected": len(arrivals["poke"]),
        "pokes_estimated": n,
        "pokes_without_update": missed,
        "latency_s": {
            "median": statistics.median(lat) if lat else None,
            "max": (max(lat) if lat else None) if missed == 0 else float("inf"),
            "by_poke": lat,  # in detection order: whether the slow ones are early, late or spread
        },
        "logs": str(tmp),
    }
    return result


def _s(value: float | None) -> str:
    """A latency for the summary line (n/a where no poke was estimated)."""
    return "n/a" if value is None else f"{value:.2f}"


TARGETS = {  # name: (what, value of a run, bound, unit)
    "ingestion_cores": ("estimator CPU, ingestion (the node's process)", 0.35, "core"),
    "estimator_lost": ("messages the estimator lost", 0, ""),
    "recorder_lost": ("messages the recorder lost", 0, ""),
    "latency_max_s": ("latency PokeEvent -> pose, max (a poke without an update: inf)", 1.5, "s"),
    "rss_growth_mb": ("estimator RSS growth over the run", 100.0, "MB"),
}


def _measures(run: dict[str, Any]) -> dict[str, float]:
    lat = run["latency_s"]["max"]
    return {
        "ingestion_cores": run["estimator_cpu_cores"]["ingestion"],
        "estimator_lost": float(sum(run["estimator_lost"].values())),
        "recorder_lost": float(sum(run["recorder_lost"].values())),
        "latency_max_s": float("inf") if lat is None else float(lat),
        "rss_growth_mb": run["estimator_rss_mb"]["max"] - run["estimator_rss_mb"]["start"],
    }


def judge(runs: list[dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """Each target judged on the worst of ``runs`` (every measure is "lower is better")."""
    worst = {k: max(_measures(r)[k] for r in runs) for k in TARGETS}
    return {
        k: {"what": what, "worst": worst[k], "target": bound, "unit": unit, "met": worst[k] <= bound}
        for k, (what, bound, unit) in TARGETS.items()
    }


def run_load_benchmarks(out_dir: Path, runs: int = 1, duration_s: float = 60.0) -> dict[str, Any]:
    """``runs`` load runs in a row; ``load.json`` has the last run's fields, every run, and the targets on the worst."""
    results = [run_load_benchmark(duration_s=duration_s) for _ in range(runs)]
    doc = {**results[-1], "runs": results, "targets": judge(results)}
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "load.json").write_text(json.dumps(doc, indent=2) + "\n", encoding="utf-8")
    for run in results:
        cpu, est = run["machine_cpu_cores"], run["estimator_cpu_cores"]
        print(
            f"machine CPU {cpu['busy']:.2f} of {cpu['cores']:.2f} cores busy: publisher {cpu['load_publisher']:.2f}, "
            f"recorder {cpu['recorder']:.2f}, estimator ingestion {est['ingestion']:.2f} "
            f"(main thread {est['ingestion_main_thread']:.2f}; others {_top(est['other_threads_by_name'])}), "
            f"its worker {est['multiscope_worker_process']:.2f}; publisher at worst "
            f"{run['publisher_max_late_s']:.2f} s late ({run['publisher_late_ticks']} ticks over 10 ms); "
            f"latency median {_s(run['latency_s']['median'])}, max {_s(run['latency_s']['max'])} s; "
            f"estimator lost {sum(run['estimator_lost'].values())}, "
            f"its longest pause between input drains {run['estimator_longest_drain_pause_s']} s"
        )
    for t in doc["targets"].values():
        print(f"{t['what']}: worst of {runs} {t['worst']:.3g} {t['unit']} (target <= {t['target']}): "
              f"{'met' if t['met'] else 'MISSED'}")  # fmt: skip
    return doc
