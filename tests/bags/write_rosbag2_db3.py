#!/usr/bin/python3
"""Writes a rosbag2 folder with the sqlite3 storage (the schema of rosbag2_storage_default_plugins:
tables schema, metadata, topics, messages) from JSON lines of serialized CDR messages
(js/write_mcap.js --messages-out), split into FILES .db3 files by time, plus metadata.yaml.
  write_rosbag2_db3.py MESSAGES.jsonl OUT_DIR FILES"""
import json
import os
import sqlite3
import sys

SCHEMA = """
CREATE TABLE schema(schema_version INTEGER PRIMARY KEY, ros_distro TEXT NOT NULL);
CREATE TABLE metadata(id INTEGER PRIMARY KEY, metadata_version INTEGER NOT NULL, metadata TEXT NOT NULL);
CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL,
                    serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL);
CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, timestamp INTEGER NOT NULL,
                      data BLOB NOT NULL);
CREATE INDEX timestamp_idx ON messages (timestamp ASC);
"""


def main():
    source, out_dir, files = sys.argv[1], sys.argv[2], int(sys.argv[3])
    messages = [json.loads(line) for line in open(source) if line.strip()]
    os.makedirs(out_dir, exist_ok=True)
    name = os.path.basename(os.path.normpath(out_dir))
    per_file = (len(messages) + files - 1) // files
    paths, counts = [], {}
    for f in range(files):
        path = f"{name}_{f}.db3"
        paths.append(path)
        db = sqlite3.connect(os.path.join(out_dir, path))
        db.executescript(SCHEMA)
        db.execute("INSERT INTO schema VALUES (3, 'humble')")
        topic_ids = {}
        # Rows inserted newest first: the reader must order by timestamp, not by row id.
        for m in reversed(messages[f * per_file:(f + 1) * per_file]):
            if m["topic"] not in topic_ids:
                topic_ids[m["topic"]] = len(topic_ids) + 1
                db.execute("INSERT INTO topics VALUES (?, ?, ?, ?, '')",
                           (topic_ids[m["topic"]], m["topic"], m["type"], m["encoding"]))
            db.execute("INSERT INTO messages (topic_id, timestamp, data) VALUES (?, ?, ?)",
                       (topic_ids[m["topic"]], int(m["t"]), bytes.fromhex(m["data"])))
            counts[(m["topic"], m["type"], m["encoding"])] = counts.get((m["topic"], m["type"], m["encoding"]), 0) + 1
        db.commit()
        db.close()
    with open(os.path.join(out_dir, "metadata.yaml"), "w") as y:
        y.write("rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: sqlite3\n")
        y.write("  relative_file_paths:\n" + "".join(f"    - {p}\n" for p in paths))
        y.write(f"  message_count: {len(messages)}\n  topics_with_message_count:\n")
        for (topic, type_, encoding), n in counts.items():
            y.write(f"    - topic_metadata:\n        name: {topic}\n        type: {type_}\n"
                    f"        serialization_format: {encoding}\n      message_count: {n}\n")


if __name__ == "__main__":
    main()
