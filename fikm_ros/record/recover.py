"""``fikm bag recover``: rebuild a valid bag from what a killed process left."""
from pathlib import Path

from mcap.writer import CompressionType, Writer

from fikm_ros.record.bag import read_bag


def recover(source: str | Path, output: str | Path) -> tuple[int, str]:
    """Copy every readable message of source into a new, finished file.

    Returns the number of messages kept and why reading stopped ('' if it did not).
    """
    bag = read_bag(source, strict=False)
    with open(output, 'wb') as stream:
        writer = Writer(stream, compression=CompressionType.ZSTD)
        writer.start(profile=bag.profile or 'ros2', library='fikm_ros recover')
        for name, data in bag.metadata.items():
            writer.add_metadata(name, data)
        schema_ids = {sid: writer.register_schema(s.name, s.encoding, s.data)
                      for sid, s in bag.schemas.items()}
        channel_ids = {c.topic: writer.register_channel(
            c.topic, c.message_encoding, schema_ids.get(c.schema_id, 0), dict(c.metadata))
            for c in bag.channels.values()}
        for m in bag.messages:
            writer.add_message(channel_ids[m.topic], log_time=m.log_time, data=m.data,
                               publish_time=m.log_time, sequence=m.sequence)
        writer.finish()
    return len(bag.messages), bag.problem
