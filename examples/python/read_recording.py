"""Reads a `skillbus record` file with the PyPI `mcap` package and decodes its messages.

    python read_recording.py run.mcap [--topic sim/pinball/transitions]

Prints one JSON line per channel: its topic, message encoding, skillbus schema and the number
of messages, and the field names of its first decoded message (CBOR payloads with cbor2,
liveliness joins and leaves as JSON).
"""

import argparse
import collections
import json

import cbor2
from mcap.reader import make_reader


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("file")
    parser.add_argument("--topic", help="only this channel")
    args = parser.parse_args()
    counts = collections.Counter()
    first = {}
    channels = {}
    with open(args.file, "rb") as f:
        reader = make_reader(f)
        for schema, channel, message in reader.iter_messages():
            if args.topic and channel.topic != args.topic:
                continue
            counts[channel.topic] += 1
            channels[channel.topic] = (channel.message_encoding, schema.name if schema else None)
            if channel.topic not in first:
                if channel.message_encoding == "cbor":
                    first[channel.topic] = cbor2.loads(message.data)
                else:
                    first[channel.topic] = json.loads(message.data)
    for topic in sorted(counts):
        value = first[topic]
        fields = sorted(value) if isinstance(value, dict) else []
        encoding, schema = channels[topic]
        print(json.dumps({"topic": topic, "encoding": encoding, "schema": schema,
                          "messages": counts[topic], "fields": fields}))


if __name__ == "__main__":
    main()
