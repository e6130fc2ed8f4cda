"""Reads a `skillbus record` file with the PyPI `mcap` package and decodes every message.

    python read_recording.py run.mcap [--topic sim/pinball/transitions]

Prints one JSON line per channel: its topic, message encoding, schema, the number of
messages, and the field names of its first message. Bus channels are CBOR (decoded with
cbor2); the derived channels (`_liveliness`, `/scene/...`, `/metrics/...`, `/log`) are JSON;
`_spec/{env}` is CBOR. A file cut short (its recorder killed) has no summary: it is then read
as a stream up to its last whole chunk.
"""

import argparse
import collections
import json

import cbor2
from mcap.exceptions import McapError
from mcap.reader import NonSeekingReader, make_reader


def messages(f):
    """Every (schema, channel, message), also of a file cut short."""
    try:
        reader = make_reader(f)
        complete = reader.get_summary() is not None
    except (McapError, EOFError, ValueError):
        complete = False
    if complete:
        yield from reader.iter_messages()
        return
    f.seek(0)
    try:
        # In file order: sorting by time would hold every message back until the end.
        yield from NonSeekingReader(f, validate_crcs=False).iter_messages(log_time_order=False)
    except (McapError, EOFError, ValueError):
        return


def decode(channel, data):
    if channel.message_encoding == "cbor":
        return cbor2.loads(data)
    if channel.message_encoding == "json":
        return json.loads(data)
    raise ValueError(f"{channel.topic}: unknown message encoding {channel.message_encoding!r}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("file")
    parser.add_argument("--topic", help="only this channel")
    args = parser.parse_args()
    counts = collections.Counter()
    first = {}
    channels = {}
    with open(args.file, "rb") as f:
        for schema, channel, message in messages(f):
            if args.topic and channel.topic != args.topic:
                continue
            value = decode(channel, message.data)
            counts[channel.topic] += 1
            channels[channel.topic] = (channel.message_encoding, schema.name if schema else None)
            first.setdefault(channel.topic, value)
    for topic in sorted(counts):
        value = first[topic]
        fields = sorted(value) if isinstance(value, dict) else []
        encoding, schema = channels[topic]
        print(json.dumps({"topic": topic, "encoding": encoding, "schema": schema,
                          "messages": counts[topic], "fields": fields}))


if __name__ == "__main__":
    main()
