"""The JSON files marsflap keeps in a case directory (its metadata, status and results): strict
JSON (no NaN) written atomically, via a temporary file and a rename."""

import json
import math
import os
from pathlib import Path

def read_json(path):
    """A JSON file marsflap wrote; ValueError naming the file when it is not valid JSON.  NaN
    tokens are still read: files written before marsflap wrote strict JSON hold them (a case
    written without a mass, a one-period run), and they must stay readable."""
    path = Path(path)
    try:
        return json.loads(path.read_text())
    except ValueError as exc:
        raise ValueError(f"{path} is not valid JSON ({exc})") from None


def _finite_or_fail(obj, path, where=""):
    if isinstance(obj, float) and not math.isfinite(obj):
        raise ValueError(f"{where or 'a value'} = {obj} is not finite: refusing to write it to "
                         f"{path} (JSON has no NaN; store null and say why)")
    if isinstance(obj, dict):
        for k, v in obj.items():
            _finite_or_fail(v, path, f"{where}.{k}" if where else str(k))
    elif isinstance(obj, (list, tuple)):
        for i, v in enumerate(obj):
            _finite_or_fail(v, path, f"{where}[{i}]")


def json_text(data, path="<json>"):
    """``data`` as strict JSON (numpy scalars as numbers, tuples as lists); ValueError naming
    ``path`` and the entry when a value is NaN or infinite (standard JSON has no NaN)."""
    def default(o):
        return o.tolist() if hasattr(o, "tolist") else float(o)
    try:
        return json.dumps(data, indent=1, default=default, allow_nan=False)
    except ValueError:
        _finite_or_fail(json.loads(json.dumps(data, default=default)), path)
        raise


def write_json_atomic(path, data):
    """Write ``data`` as strict JSON (:func:`json_text`) via a temporary file and a rename."""
    path = Path(path)
    text = json_text(data, path)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text)
    os.replace(tmp, path)
