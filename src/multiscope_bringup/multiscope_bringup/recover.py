"""Recover a bag whose recorder was killed: copy every complete message into a new, finalised rosbag2 MCAP bag.

The recorder closes and flushes a chunk every second, so a killed recording is a valid MCAP prefix (header, schemas,
channels, complete chunks) possibly followed by a torn chunk, with no summary and no metadata.yaml. This reads the
prefix with ``mcap``'s streaming reader until the first incomplete record and rewrites it with rosbags.
"""

from __future__ import annotations

from pathlib import Path

from mcap.exceptions import McapError
from mcap.records import Channel, Message, Schema
from mcap.stream_reader import StreamReader
from rosbags.rosbag2 import StoragePlugin, Writer

from multiscope_bringup.bag import typestore


def recover_bag(broken: Path, out: Path) -> dict[str, int]:
    """Write the complete messages of ``broken`` (a bag directory or .mcap) to the new bag ``out``; counts per topic."""
    files = sorted(broken.glob("*.mcap")) if broken.is_dir() else [broken]
    if not files:
        raise FileNotFoundError(f"no .mcap file in {broken}")
    if out.exists():
        raise FileExistsError(f"output {out} exists (refusing to overwrite)")
    store = typestore()
    schemas: dict[int, Schema] = {}
    channels: dict[int, Channel] = {}
    counts: dict[str, int] = {}
    writer = Writer(out, version=9, storage_plugin=StoragePlugin.MCAP)
    writer.open()
    conns = {}
    try:
        for path in files:
            with path.open("rb") as f:
                try:
                    for record in StreamReader(f, skip_magic=False, emit_chunks=False).records:
                        if isinstance(record, Schema):
                            schemas[record.id] = record
                        elif isinstance(record, Channel):
                            channels[record.id] = record
                        elif isinstance(record, Message) and record.channel_id in channels:
                            ch = channels[record.channel_id]
                            if ch.topic not in conns:
                                msgtype = schemas[ch.schema_id].name
                                conns[ch.topic] = writer.add_connection(ch.topic, msgtype, typestore=store)
                            writer.write(conns[ch.topic], record.log_time, record.data)
                            counts[ch.topic] = counts.get(ch.topic, 0) + 1
                except (McapError, EOFError, ValueError, KeyError):
                    pass  # the torn tail of a killed recording: everything before it is kept
    finally:
        writer.close()
    return counts
