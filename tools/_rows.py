"""The resumable result file of a study tool: a JSON list of rows, each with a unique ``key``.

``load_rows`` returns {key: row} (empty when the file does not exist yet); ``save_rows`` writes
all rows atomically (a temporary file renamed onto the output), so a study stopped mid-way keeps
every finished row and resumes where it stopped."""
import json
import os


def load_rows(path: str) -> dict:
    if not os.path.exists(path):
        return {}
    with open(path) as fh:
        return {r["key"]: r for r in json.load(fh)}


def save_rows(path: str, rows: dict, indent=None):
    os.makedirs(os.path.dirname(path) or ".", exist_ok=True)
    with open(path + ".tmp", "w") as fh:
        json.dump(list(rows.values()), fh, indent=indent)
    os.replace(path + ".tmp", path)
