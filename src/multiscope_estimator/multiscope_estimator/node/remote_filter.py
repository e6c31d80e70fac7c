"""The MultiSCOPE filter in a worker process, so that updates do not compete with 1 kHz ingestion for the GIL.

Measured at 2 x 1 kHz (``benchmark load``): with the update on a thread, the node's Python main thread (callbacks,
pairing, kinematics, detection) and the update share one interpreter lock and the update took several times its
idle duration. Here the node's worker thread sends each ``Poke`` to a dedicated process (started with ``spawn``)
that holds a ``MultiScope`` built from the node's ``EstimatorSpec`` (same models, settings and seed, so the results
are identical to an in-process filter) and waits, without the GIL, for the ``ActionResult``. The next-poke ranking
(``policy.rank``, 80 ms a poke on the fixture) runs there too, for the same reason, on the same models. Messages are
pickled over a private pipe between these two processes only; nothing from parameters or bags is unpickled.
"""

from __future__ import annotations

import contextlib
import multiprocessing
from multiprocessing.connection import Connection
from typing import Any

from multiscope_estimator.core.filter.results import ActionResult
from multiscope_estimator.core.policy.ranked import Ranking
from multiscope_estimator.core.sensing.poke import Poke


def _serve(conn: Connection, spec_json: str) -> None:
    """Worker process: build the filter, then answer requests until ``("close",)``.

    ``("update", poke)``: one filter update; ``("rank", args)``: ``policy.rank`` of the tool; ``("reset",)``.
    """
    import numpy as np  # noqa: PLC0415

    from multiscope_estimator.core.filter.multiscope import MultiScope  # noqa: PLC0415
    from multiscope_estimator.core.geometry.objects import load_object  # noqa: PLC0415
    from multiscope_estimator.core.policy.ranking import rank  # noqa: PLC0415
    from multiscope_estimator.core.spec import EstimatorSpec  # noqa: PLC0415

    try:
        spec = EstimatorSpec.from_json(spec_json)
        models = (load_object(spec.tool), load_object(spec.probe))
        cfg = spec.pipeline_config()

        def fresh() -> MultiScope:
            return MultiScope(*models, cfg.filter, np.random.default_rng(cfg.seed))

        filt = fresh()
    except Exception as err:  # the node reports it in one line
        conn.send(("error", f"{type(err).__name__}: {err}"))
        return
    conn.send(("ready", None))
    while True:
        try:
            msg = conn.recv()
        except EOFError:
            return
        if msg[0] == "close":
            return
        try:
            if msg[0] == "reset":
                filt = fresh()
                conn.send(("ok", None))
            elif msg[0] == "rank":
                conn.send(("ok", rank(models[0], *msg[1])))
            else:
                conn.send(("ok", filt.update(msg[1])))
        except Exception as err:  # reported to the node, which counts it; the worker keeps serving
            conn.send(("error", f"{type(err).__name__}: {err}"))


class RemoteFilter:
    """A ``PokeFilter`` whose ``update`` runs in the worker process (see the module docstring)."""

    def __init__(self, spec_json: str, start_timeout_s: float = 120.0) -> None:
        ctx = multiprocessing.get_context("spawn")
        self._conn, child = ctx.Pipe()
        self._proc: Any = ctx.Process(target=_serve, args=(child, spec_json), daemon=True, name="multiscope-filter")
        self._proc.start()
        child.close()
        if not self._conn.poll(start_timeout_s):
            self.close()
            raise RuntimeError("the MultiSCOPE worker process did not start")
        try:
            self._call(None)  # the "ready" message, or the worker's start-up error
        except RuntimeError:
            self.close()
            raise
        self._started = False

    def _call(self, request: tuple[Any, ...] | None) -> Any:
        try:
            if request is not None:
                self._conn.send(request)
            kind, value = self._conn.recv()
        except (EOFError, OSError) as err:  # the pipe broke: the process is gone
            raise RuntimeError("the MultiSCOPE worker process died") from err
        if kind == "error":
            raise RuntimeError(value)
        return value

    def fresh(self) -> RemoteFilter:
        """Reset to the start of a new estimation and return self (the pipeline's factory; the first call is free)."""
        if self._started:
            self._call(("reset",))
        self._started = True
        return self

    def update(self, poke: Poke) -> ActionResult:
        """One MultiSCOPE update in the worker; raises ``RuntimeError`` if it failed there."""
        result: ActionResult = self._call(("update", poke))
        return result

    def rank(self, *args: Any) -> Ranking:
        """``policy.rank`` of the tool model with ``args`` (after the tool), in the worker."""
        ranking: Ranking = self._call(("rank", args))
        return ranking

    @property
    def alive(self) -> bool:
        """Whether the worker process is running."""
        return bool(self._proc.is_alive())

    def close(self) -> None:
        """Stop the worker process."""
        with contextlib.suppress(OSError, ValueError):
            self._conn.send(("close",))
        self._proc.join(timeout=5.0)
        if self._proc.is_alive():
            self._proc.kill()
