"""Run outputs on disk: HDF5 snapshots and ``summary.json`` (docs/design.md §2).

Snapshot layout (SWIFT/GADGET-like), one file per output time::

    Header       attrs  Time, Step, Dimension, NumPart_Total, BoxSize (3 values), Scene,
                        Code = "taichi_srsph", CodeVersion (+ any ``extra_header`` attrs)
    Parameters   attrs  every run parameter, nested dicts flattened with '.'
    PartType0    one contiguous, uncompressed dataset per particle quantity, row i = particle i
                 (Coordinates N x 3 with unused axes zero, Velocities, ParticleIDs, ...)
    Restart      (optional) the raw simulation state for ``scene --restart``: every carried
                 field of every real particle (fluid and frozen) in memory order and native
                 precision, and attrs with the run's clock and resolved parameters (JSON)

Contract
--------
* Every file is written to a hidden temporary name in the destination directory and
  ``os.replace``-d onto its final name, so a file carrying the final name is always complete;
  if writing fails, the temporary file is removed and the error propagates (no final-name file).
* ``NumPart_Total`` is a scalar (fluid particles only); every dataset in ``PartType0`` must have
  that many rows, otherwise :func:`write_snapshot` raises ``ValueError`` before touching the disk.
* Parameter values: ``None`` is stored as the string ``"none"`` (read back as ``"none"``: the
  mapping is one-way), bools/strings/numbers as themselves, tuples/lists as arrays.
* :func:`read_snapshot` raises :class:`SnapshotError` (a ``ValueError``) for a missing or
  unreadable file or a missing group, naming the file.
* ``summary.json`` is written atomically too; NumPy scalars/arrays become JSON numbers/lists and
  NaN/inf become ``null`` (strict JSON, readable by any parser).
"""
from __future__ import annotations

import dataclasses
import enum
import json
import math
import os
import re
from contextlib import contextmanager, suppress
from pathlib import Path
from typing import Any, Iterator, Mapping

import numpy as np

CODE_NAME = "taichi_srsph"
SNAPSHOT_PATTERN = re.compile(r"^snapshot_(\d{4,})\.h5$")
GROUPS = ("Header", "Parameters", "PartType0")


class SnapshotError(ValueError):
    """A snapshot file is missing, unreadable or lacks a required group."""


# ----------------------------------------------------------------------------- helpers


def snapshot_name(index: int) -> str:
    """File name of snapshot number ``index``: ``snapshot_0000.h5``."""
    if int(index) < 0:
        raise ValueError(f"snapshot index must be >= 0, got {index}")
    return f"snapshot_{int(index):04d}.h5"


def list_snapshots(directory: str | os.PathLike) -> list[Path]:
    """The complete snapshots in ``directory``, sorted by index (temporary files excluded)."""
    d = Path(directory)
    if not d.is_dir():
        return []
    found = [(int(m.group(1)), p) for p in d.iterdir() if (m := SNAPSHOT_PATTERN.match(p.name))]
    return [p for _, p in sorted(found)]


def pad3(a: np.ndarray) -> np.ndarray:
    """Pad per-particle vectors of shape (N,), (N,1), (N,2) or (N,3) to (N,3) with zeros."""
    a = np.asarray(a)
    if a.ndim == 1:
        a = a[:, None]
    if a.ndim != 2 or not 1 <= a.shape[1] <= 3:
        raise ValueError(f"pad3 expects shape (N,), (N,1), (N,2) or (N,3), got {a.shape}")
    if a.shape[1] == 3:
        return a
    out = np.zeros((a.shape[0], 3), dtype=a.dtype)
    out[:, : a.shape[1]] = a
    return out


def flatten_parameters(params: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """Flatten nested mappings (and dataclass instances) with '.'; values made HDF5-friendly."""
    flat: dict[str, Any] = {}
    for key, value in params.items():
        name = f"{prefix}{key}"
        if dataclasses.is_dataclass(value) and not isinstance(value, type):
            value = dataclasses.asdict(value)
        if isinstance(value, Mapping):
            flat.update(flatten_parameters(value, prefix=name + "."))
        else:
            flat[name] = _attr_value(value)
    return flat


def _attr_value(value: Any) -> Any:
    """One parameter value as something h5py stores as an attribute."""
    if value is None:
        return "none"
    if isinstance(value, enum.Enum):
        return value.name
    if isinstance(value, (bool, np.bool_, int, float, str, np.number)):
        return value
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    if isinstance(value, np.ndarray) and value.dtype.kind in "biuf":
        return value
    if isinstance(value, (tuple, list, np.ndarray)):
        try:
            arr = np.asarray(value, dtype=object)
        except ValueError:  # ragged nesting: keep it readable
            return str(value)
        items = ["none" if v is None else v for v in arr.ravel()]
        if all(isinstance(v, (bool, np.bool_, int, float, np.number)) for v in items):
            return np.asarray(items).reshape(arr.shape)
        import h5py  # any string or object in the sequence: store all as strings

        return np.array([str(v) for v in items], dtype=h5py.string_dtype()).reshape(arr.shape)
    return str(value)


def _py(value: Any) -> Any:
    """HDF5 attribute value back to a plain Python value (scalars) or NumPy array."""
    if isinstance(value, bytes):
        return value.decode()
    if isinstance(value, np.ndarray):
        if value.dtype.kind in "OS":
            return np.array([v.decode() if isinstance(v, bytes) else v for v in value.ravel()],
                            dtype=object).reshape(value.shape)
        return value
    if isinstance(value, np.generic):
        return value.item()
    return value


@contextmanager
def atomic_path(path: str | os.PathLike, suffix: str) -> Iterator[str]:
    """Yield a temporary path next to ``path``; on success rename onto it, on failure delete it."""
    final = Path(path)
    final.parent.mkdir(parents=True, exist_ok=True)
    # hidden, per-process name in the same directory (same file system: os.replace is atomic);
    # created by the writer itself so it gets the usual umask permissions
    tmp = str(final.parent / f".{final.name}.{os.getpid()}{suffix}")
    try:
        yield tmp
        os.replace(tmp, final)
    except BaseException:
        with suppress(OSError):
            os.unlink(tmp)
        raise


# ----------------------------------------------------------------------------- snapshots


@dataclasses.dataclass
class Snapshot:
    """Contents of one snapshot: ``header`` and ``parameters`` attribute dicts, ``particles``."""

    path: Path
    header: dict[str, Any]
    parameters: dict[str, Any]
    particles: dict[str, np.ndarray]

    @property
    def time(self) -> float:
        return float(self.header["Time"])

    @property
    def step(self) -> int:
        return int(self.header["Step"])

    @property
    def dimension(self) -> int:
        return int(self.header["Dimension"])

    @property
    def num_particles(self) -> int:
        return int(self.header["NumPart_Total"])


def write_snapshot(path: str | os.PathLike, *, time: float, step: int, dimension: int,
                   box_size, scene: str, parameters: Mapping[str, Any],
                   particles: Mapping[str, np.ndarray],
                   extra_header: Mapping[str, Any] | None = None,
                   restart: Mapping[str, Any] | None = None) -> Path:
    """Write one snapshot atomically; returns the final path.

    ``box_size``: scalar, sequence of up to 3 values (padded with 0 for unused/unbounded axes)
    or ``None`` (all zero).  ``particles`` maps dataset name to an array with one row per
    particle; pass vectors through :func:`pad3` to get the N x 3 layout.  ``extra_header``
    adds attributes to ``Header`` (e.g. ``Arch``, ``Precision``).  ``restart`` =
    ``{"fields": {name: array}, "attrs": {name: scalar or str}}`` fills the ``Restart`` group.
    """
    import h5py

    from . import __version__

    arrays = {k: np.ascontiguousarray(v) for k, v in particles.items()}
    counts = {k: (a.shape[0] if a.ndim else -1) for k, a in arrays.items()}
    n = counts.get("Coordinates", next(iter(counts.values()), 0))
    bad = {k: c for k, c in counts.items() if c != n}
    if bad:
        raise ValueError(f"every PartType0 dataset needs {n} rows; got {bad}")
    box = np.zeros(3)
    if box_size is not None:
        b = np.atleast_1d(np.asarray(box_size, dtype=np.float64))
        if b.ndim != 1 or b.size > 3:
            raise ValueError(f"box_size must have at most 3 values, got {box_size!r}")
        box[: b.size] = b

    with atomic_path(path, ".tmp") as tmp:
        with h5py.File(tmp, "w") as f:
            hdr = f.create_group("Header").attrs
            hdr["Time"] = float(time)
            hdr["Step"] = np.int64(step)
            hdr["Dimension"] = np.int32(dimension)
            hdr["NumPart_Total"] = np.int64(n)
            hdr["BoxSize"] = box
            hdr["Scene"] = str(scene)
            hdr["Code"] = CODE_NAME
            hdr["CodeVersion"] = str(__version__)
            for k, v in flatten_parameters(extra_header or {}).items():
                hdr[k] = v
            par = f.create_group("Parameters").attrs
            for k, v in flatten_parameters(parameters).items():
                par[k] = v
            g = f.create_group("PartType0")
            for k, a in arrays.items():
                g.create_dataset(k, data=a)  # contiguous, uncompressed: fast to write and read
            if restart is not None:
                r = f.create_group("Restart")
                for k, a in restart["fields"].items():
                    r.create_dataset(k, data=np.ascontiguousarray(a))
                for k, v in restart["attrs"].items():
                    r.attrs[k] = v
    return Path(path)


def read_restart(path: str | os.PathLike) -> dict:
    """The ``Restart`` group of a snapshot: ``{"fields": {...}, "attrs": {...}, "header": {...}}``.

    Raises :class:`SnapshotError` naming the file if it is missing, unreadable or has no
    ``Restart`` group (e.g. written by another code)."""
    import h5py

    p = Path(path)
    if not p.is_file():
        raise SnapshotError(f"snapshot {p} does not exist")
    try:
        with h5py.File(p, "r") as f:
            if "Restart" not in f or "Header" not in f:
                raise SnapshotError(f"snapshot {p} has no Restart group: it cannot be continued")
            r = f["Restart"]
            return {"fields": {k: r[k][()] for k in r.keys()},
                    "attrs": {k: _py(v) for k, v in r.attrs.items()},
                    "header": {k: _py(v) for k, v in f["Header"].attrs.items()}}
    except SnapshotError:
        raise
    except (OSError, KeyError, ValueError) as exc:
        raise SnapshotError(f"snapshot {p} is not a readable HDF5 file: {exc}") from exc


def read_snapshot(path: str | os.PathLike, fields: list[str] | None = None) -> Snapshot:
    """Read a snapshot (all ``PartType0`` datasets, or only ``fields``) into memory."""
    import h5py

    p = Path(path)
    if not p.is_file():
        raise SnapshotError(f"snapshot {p} does not exist")
    try:
        with h5py.File(p, "r") as f:
            missing = [g for g in GROUPS if g not in f]
            if missing:
                raise SnapshotError(f"snapshot {p} lacks group(s) {', '.join(missing)}")
            header = {k: _py(v) for k, v in f["Header"].attrs.items()}
            params = {k: _py(v) for k, v in f["Parameters"].attrs.items()}
            g = f["PartType0"]
            names = list(g.keys()) if fields is None else list(fields)
            absent = [k for k in names if k not in g]
            if absent:
                raise SnapshotError(f"snapshot {p} lacks dataset(s) {', '.join(absent)}")
            particles = {k: g[k][()] for k in names}
    except SnapshotError:
        raise
    except (OSError, KeyError, ValueError) as exc:
        raise SnapshotError(f"snapshot {p} is not a readable HDF5 file: {exc}") from exc
    for k in ("Time", "Step", "Dimension", "NumPart_Total"):
        if k not in header:
            raise SnapshotError(f"snapshot {p} Header lacks attribute {k}")
    return Snapshot(p, header, params, particles)


# ----------------------------------------------------------------------------- summary.json


def to_jsonable(obj: Any) -> Any:
    """Recursively convert NumPy/Path/tuple values to JSON types; NaN and +-inf become None."""
    if isinstance(obj, Mapping):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple, set, frozenset)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    if isinstance(obj, np.generic):
        return to_jsonable(obj.item())
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, complex):
        return [to_jsonable(obj.real), to_jsonable(obj.imag)]
    if obj is None or isinstance(obj, (bool, int, str)):
        return obj
    if isinstance(obj, os.PathLike):
        return os.fspath(obj)
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return to_jsonable(dataclasses.asdict(obj))
    return str(obj)


def write_summary(path: str | os.PathLike, summary: Mapping[str, Any]) -> Path:
    """Write ``summary`` as strict JSON (indented) atomically; returns the final path."""
    text = json.dumps(to_jsonable(summary), indent=2, allow_nan=False)
    with atomic_path(path, ".tmp") as tmp:
        with open(tmp, "w", encoding="utf-8") as fh:
            fh.write(text + "\n")
    return Path(path)


def read_summary(path: str | os.PathLike) -> dict[str, Any]:
    """Load a ``summary.json`` written by :func:`write_summary`."""
    with open(path, encoding="utf-8") as fh:
        return json.load(fh)
