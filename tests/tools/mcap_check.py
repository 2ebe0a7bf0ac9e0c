"""Read a crab recording with Python's mcap package, an MCAP reader independent of ours.

Prints one JSON object: messages per topic, each topic's schema name, and
the metadata records' names in file order. Exits 1 if the file does not
read to its end.
"""
import json
import sys

from mcap.reader import make_reader


def main(path):
    counts, schemas = {}, {}
    with open(path, "rb") as f:
        reader = make_reader(f)
        for schema, channel, _message in reader.iter_messages():
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
            schemas[channel.topic] = schema.name if schema else ""
        f.seek(0)
        names = [m.name for m in make_reader(f).iter_metadata()]
    print(json.dumps({"counts": counts, "schemas": schemas, "metadata": names}))


if __name__ == "__main__":
    main(sys.argv[1])
