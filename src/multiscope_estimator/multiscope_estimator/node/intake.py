"""One input topic's drained payloads as stamped feed calls: read as a batch where they can be, else one by one.

``BatchReader`` (``node/cdr.py``) reads the payloads that share the topic's layout into arrays; the boundary's row
checks (``joint_rows``, ``wrench_rows``) say which rows the per-message checks surely accept, and those rows go
straight to the pipeline. Every other payload (another layout, a row those checks would reject or leave to the
per-message check) is decoded to a message and handed to the topic's message callback, which validates, counts and
rejects exactly as it does for a message fed by hand. So each rejection has one home, the boundary's per-message
functions, and a fast row is only ever one that path would have fed with the same values.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from multiscope_estimator.node.boundary import InputRejectedError, stamp_ns
from multiscope_estimator.node.cdr import Batch, BatchReader, Layout
from multiscope_estimator.node.inbox import RawMessage

# (stamp ns, function, its arguments): what ``EstimatorNode.ingest`` merges by stamp and calls in order
Entry = tuple[int, Callable[..., None], tuple[Any, ...]]
# a batch -> the values to feed (n, k) and which rows to feed; raises InputRejectedError to leave all to the callback
RowCheck = Callable[[Batch], tuple[NDArray[np.float64], NDArray[np.bool_]]]


class TopicIntake:
    """The entries of one topic's drained payloads, in arrival order (see the module docstring)."""

    def __init__(
        self,
        parse: Callable[[bytes], Layout],
        rows: RowCheck,
        decode: Callable[[bytes], Any],
        on_message: Callable[[Any], None],
        on_values: Callable[[int, NDArray[np.float64]], None],
        received: Callable[[int], None],
    ) -> None:
        """Callbacks of the topic.

        ``decode``: payload -> message or None (malformed, counted by it); ``on_message``: the message callback;
        ``on_values(stamp_ns, values)``: feed one accepted row; ``received(n)``: count n messages taken as rows.
        """
        self._reader = BatchReader(parse)
        self._rows = rows
        self._decode = decode
        self._on_message = on_message
        self._on_values = on_values
        self._received = received
        self.rows = 0  # payloads fed as rows of a batch (the rest went one by one through ``on_message``)

    def _fast(self, payloads: list[bytes]) -> dict[int, tuple[int, NDArray[np.float64]]]:
        batch = self._reader.read(payloads)
        if batch is None:
            return {}
        try:
            values, ok = self._rows(batch)
        except InputRejectedError:
            return {}  # every row is rejected: the callback counts each with its reason
        return {i: (batch.stamps_ns[k], values[k]) for k, i in enumerate(batch.indices) if ok[k]}

    def entries(self, messages: list[RawMessage]) -> list[Entry]:
        """Every payload's entry (a malformed one has none: ``decode`` counted it)."""
        payloads = [data for data, _ in messages]
        fast = self._fast(payloads)
        out: list[Entry] = []
        for i, data in enumerate(payloads):
            row = fast.get(i)
            if row is not None:
                out.append((row[0], self._on_values, row))
                continue
            msg = self._decode(data)
            if msg is not None:
                out.append((stamp_ns(msg), self._on_message, (msg,)))
        if fast:
            self._received(len(fast))
            self.rows += len(fast)
        return out
