"""The reliability cases: each one runs, judges itself against its expectation, and says what it observed.

``tests/test_reliability.py`` asserts every case; ``multiscope benchmark reliability`` renders the same results as
RELIABILITY.md. Run-time cases go through a real estimator_node (``harness``); the others through the CLI and the
node's configure step.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from multiscope_estimator.node.boundary import stamp_ns
from multiscope_evaluation.reliability import streams as st
from multiscope_evaluation.reliability.harness import Outcome, feed, make_node, outcome, run_stream

BAG = Path(__file__).resolve().parents[4] / "bags" / "wrench_5pokes"


@dataclass(frozen=True)
class CaseResult:
    """One row of RELIABILITY.md."""

    case: str
    expected: str
    observed: str
    ok: bool
    lost: int | None = None  # messages delivered to the node but not counted as received


@dataclass
class Setup:
    """What the run-time cases share: a ROS context, the fixture stream, and the clean stream's outcome."""

    context: Any
    stream: st.Stream
    clean: Outcome


def _lost(stream: st.Stream, out: Outcome) -> int:
    return len(stream) - sum(out.received.values())


def _reasons(out: Outcome) -> str:
    return ", ".join(f"{k}: {v}" for k, v in sorted(out.reasons.items())) or "none"


def corrupted_copies(s: Setup) -> list[CaseResult]:
    """Every corrupted-copy kind at once; one row per kind."""
    dirty, inserted = st.inject_copies(s.stream)
    out = run_stream(s.context, dirty)
    same = out.same_estimates(s.clean)
    rows = []
    reasons = [reason for _, _, reason in st.COPY_FAULTS.values()]
    assert len(set(reasons)) == len(reasons), "each fault kind needs its own counter, or one row passes on another's"
    for kind, (_, _, reason) in st.COPY_FAULTS.items():
        got = out.reasons.get(reason, 0)
        rows.append(
            CaseResult(
                kind,
                f"rejected and counted as `{reason}`; estimates unchanged",
                f"{inserted[kind]} injected, `{reason}` = {got}; estimates bit-identical: {same}",
                got == inserted[kind] > 0 and same and out.warnings <= len(st.COPY_FAULTS),
                _lost(dirty, out),
            )
        )
    return rows


def reordered_joints(s: Setup) -> list[CaseResult]:
    """Joint names reordered and an extra joint on every message."""
    stream = st.reorder_and_extend_joints(s.stream)
    out = run_stream(s.context, stream)
    same = out.same_estimates(s.clean)
    return [
        CaseResult(
            "joint names reordered, plus an extra joint",
            "accepted (matched by name); estimates unchanged",
            f"rejections: {_reasons(out)}; estimates bit-identical: {same}",
            same and not out.reasons,
            _lost(stream, out),
        )
    ]


def silent_arm(s: Setup) -> list[CaseResult]:
    """The probe arm silent for 0.3 s in the middle of the third poke."""
    start, end = st.contact_intervals(BAG)[2]
    stream = st.silence_arm(s.stream, "panda_2", (start + end) // 2, 300_000_000)
    out = run_stream(s.context, stream)
    got = out.reasons.get("input_gap_during_contact", 0)
    return [
        CaseResult(
            "one arm silent for 0.3 s in the middle of a poke",
            "that poke discarded as `input_gap_during_contact`; the next pokes work (4 of 5 estimated)",
            f"`input_gap_during_contact` = {got}; {len(out.estimates)} pokes estimated",
            got == 1 and len(out.estimates) == 4,
            _lost(stream, out),
        )
    ]


def never_released(s: Setup) -> list[CaseResult]:
    """A force that appears at the last poke and never goes away."""
    start, end = st.contact_intervals(BAG)[4]
    stream = st.never_release(s.stream, (start + end) // 2)
    out = run_stream(s.context, stream)
    got = out.reasons.get("contact_never_released", 0)
    return [
        CaseResult(
            "a poke that never releases (arms still in contact for 12 s)",
            "dropped after 10 s as `contact_never_released`; earlier pokes kept",
            f"`contact_never_released` = {got}; {len(out.estimates)} pokes estimated",
            got == 1 and len(out.estimates) == 4,
            _lost(stream, out),
        )
    ]


def clock_restart(s: Setup) -> list[CaseResult]:
    """The simulator restarted: stamps jump back to the start of the run after two pokes."""
    cut = st.contact_intervals(BAG)[1][1] + 500_000_000
    stream = st.restart_clock(s.stream, cut)
    out = run_stream(s.context, stream)
    got = out.reasons.get("time_jump_backwards_reset", 0)
    return [
        CaseResult(
            "simulator restarted (stamps jump back 10+ s)",
            "input buffers reset and counted as `time_jump_backwards_reset`; all later pokes detected (2 + 5)",
            f"`time_jump_backwards_reset` = {got}; {len(out.estimates)} pokes estimated",
            got >= 1 and len(out.estimates) == 7,
            _lost(stream, out),
        )
    ]


def estimator_restart(s: Setup) -> list[CaseResult]:
    """The estimator killed after two pokes and a new one started on the rest of the run."""
    cut = st.contact_intervals(BAG)[1][1] + 500_000_000
    head = [(t, m) for t, m in s.stream if stamp_ns(m) < cut]
    rest = [(t, m) for t, m in s.stream if stamp_ns(m) >= cut]
    first = make_node(s.context)
    try:
        feed(first, head)
        n_first = len(outcome(first).estimates)
    finally:
        first.destroy_node()
    second = run_stream(s.context, rest)
    return [
        CaseResult(
            "estimator restarted during a run",
            "the new node starts a new estimation (`~/reset` semantics) and estimates the remaining 3 pokes",
            f"first node: {n_first} pokes; restarted: {len(second.estimates)} pokes, rejections: {_reasons(second)}",
            n_first == 2 and len(second.estimates) == 3,
            _lost(rest, second),
        )
    ]


RUNTIME_CASES: dict[str, Callable[[Setup], list[CaseResult]]] = {
    "corrupted_copies": corrupted_copies,
    "reordered_joints": reordered_joints,
    "silent_arm": silent_arm,
    "never_released": never_released,
    "clock_restart": clock_restart,
    "estimator_restart": estimator_restart,
}


def setup(context: Any) -> Setup:
    """Load the fixture stream and run it clean once."""
    stream = st.load_stream(BAG)
    clean = run_stream(context, stream)
    if len(clean.estimates) != 5 or clean.reasons:
        raise RuntimeError(f"clean fixture stream gave {len(clean.estimates)} pokes, rejections {clean.reasons}")
    return Setup(context, stream, clean)
