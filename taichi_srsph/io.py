"""Run outputs on disk: HDF5 snapshots and ``summary.json`` (docs/design.md §2).

Snapshots follow the SWIFT snapshot layout (as swiftsimio reads it), one file per output time::

    Header       attrs  Code = "SWIFT" (the layout, the marker yt's readers key on),
                        Producer = "taichi_srsph", CodeVersion, Scene, RunName, Step,
                        Time, Dimension, Redshift = 0, Scale-factor = 1 (length-1 arrays, as SWIFT
                        writes them), BoxSize, Shift, Periodicity (3 values each),
                        NumPart_ThisFile / NumPart_Total / NumPart_Total_HighWord / MassTable (7
                        particle types, gas only), NumFilesPerSnapshot, OutputType = "FullVolume"
                        (+ any ``extra_header`` attrs, e.g. Status)
    Units, InternalCodeUnits   the code units (c = 1) in cgs: :data:`UNITS_CGS`
    Cosmology (Cosmological run = 0), Policy, RuntimePars (PeriodicBoundariesOn), HydroScheme
                 (scheme, kernel, Γ, η, CFL), SubgridScheme (empty), Code (producer and version)
    Parameters   attrs  every run parameter, nested dicts flattened with '.'
    PartType0    one contiguous, uncompressed dataset per row of :data:`SCHEMA`, row i = particle
                 i, each with SWIFT's unit attributes ("U_M exponent" ... "Description")
    Restart      (optional) the raw simulation state for ``scene --restart``: every carried
                 field of every real particle (fluid and frozen) in memory order and native
                 precision, and attrs with the run's clock and resolved parameters (JSON)

What the SWIFT names hold (what a reader of SWIFT files gets)
-------------------------------------------------------------
* ``Masses`` = ν (baryon number, conserved per particle) and ``Densities`` = N = Σ_j ν_j W_ij,
  the lab-frame baryon density (the code's kernel sum, KIS25 §2.3), so Masses/Densities = V is
  the particle volume and an SPH deposit Σ_j m_j W reproduces N: yt's and swiftsimio's
  "density" is the **lab-frame** N = γ n. The rest-frame n = N/γ is ``RestFrameDensities``.
* ``SmoothingLengths`` = √2 h: SWIFT's smoothing length is twice the kernel's per-axis standard
  deviation (h_S = 2σ, Dehnen & Aly 2012 §2.2, for every kernel and dimension), and the Gaussian
  W = (h√π)^{-d} exp(−r²/h²) has σ = h/√2; so any compact kernel of support H = γ_K h_S
  (γ_K from the same paper, Table 1) has the Gaussian's second moment. The Gaussian's own h
  (1/e width; its sums are cut at 3h) is ``GaussianWidths``. yt instead cuts its kernels at
  the radius it reads as the smoothing length: :mod:`taichi_srsph.yt_frontend` scales h_S by
  yt's γ_K (cubic spline: √3, 1.778, √(10/3) in 1, 2, 3D: H = 2.449 h, 2.514 h, 2.582 h).
* ``Coordinates`` = x + Shift: readers take the domain to be [0, BoxSize], the scenes' domains
  are not (vacuum1d x ∈ [−0.5, 1], the jet reservoirs at x < 0), so every axis is shifted by
  ``Header/Shift`` = −(lower domain corner); the code-frame positions are Coordinates − Shift
  (:attr:`Snapshot.positions`). The domain is the scene's box, widened to hold every particle
  (plus 3 h) where particles have left it. Periodic axes wrap positions into [0, BoxSize).
* 1D/2D runs: ``Dimension`` = d; the unused axes have the largest used width as their BoxSize
  and hold the particles in their middle (Shift = BoxSize/2, the code-frame coordinate 0), so
  slices and projections through the particles need no offset. Densities and pressures have
  the dimension's units (mass per length^d): "U_L exponent" = −d for a density.
* ``Velocities`` (v in units of c), ``InternalEnergies`` ε = (H − 1)/Γ per unit rest mass,
  ``Pressures`` P (rest frame), ``ParticleIDs``, plus the code's ``BaryonNumbers`` (= Masses),
  ``LabDensities`` (= Densities), ``LorentzFactors``, ``CanonicalMomenta`` S = γHv,
  ``CanonicalEnergies`` e = γH − P/N.

Contract
--------
* Every file is written to a hidden temporary name in the destination directory and
  ``os.replace``-d onto its final name, so a file carrying the final name is always complete;
  if writing fails, the temporary file is removed and the error propagates (no final-name file).
* :func:`write_snapshot` takes the particle state by source name (:data:`SOURCES`) and builds
  every dataset from :data:`SCHEMA`; a missing source or a row count that differs from the
  positions' raises ``ValueError`` before touching the disk.
* Parameter values: ``None`` is stored as the string ``"none"`` (read back as ``"none"``: the
  mapping is one-way), bools/strings/numbers as themselves, tuples/lists as arrays.
* :func:`read_snapshot` returns the datasets as stored and the Header with its length-1
  arrays as scalars; it raises :class:`SnapshotError` (a ``ValueError``) for a missing or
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


# ----------------------------------------------------------------------------- snapshot schema

#: speed of light in cm/s (CODATA): the code's unit of time is the light-crossing time of its
#: unit of length
C_CGS = 2.99792458e10
#: code units in cgs, c = 1: the equations are scale-free, so the scale is nominal (1 cm, 1 cm/c,
#: 1 g); a mass is a baryon number in units of the baryon rest mass, an energy is in m_b c²
UNITS_CGS = {"U_M": 1.0, "U_L": 1.0, "U_t": 1.0 / C_CGS, "U_I": 1.0, "U_T": 1.0}
_UNIT_NAMES = {"U_M": "Unit mass in cgs (U_M)", "U_L": "Unit length in cgs (U_L)",
               "U_t": "Unit time in cgs (U_t)", "U_I": "Unit current in cgs (U_I)",
               "U_T": "Unit temperature in cgs (U_T)"}
_CGS_SYMBOLS = {"U_M": "g", "U_L": "cm", "U_t": "s", "U_I": "A", "U_T": "K"}
#: SWIFT's smoothing length h_S = 2σ (Dehnen & Aly 2012 §2.2) of the Gaussian exp(−r²/h²),
#: whose per-axis standard deviation is σ = h/√2
SWIFT_H_PER_GAUSSIAN_H = math.sqrt(2.0)
#: SWIFT numbers seven particle types; every particle here is gas (PartType0)
PARTICLE_TYPES = 7
SWIFT_CODE = "SWIFT"


@dataclasses.dataclass(frozen=True)
class Units:
    """Exponents of the code units of mass, length and time: length^(L + per_dim·d)."""

    M: float = 0.0
    L: float = 0.0
    t: float = 0.0
    per_dim: float = 0.0

    def exponents(self, dim: int) -> dict[str, float]:
        return {"U_M": self.M, "U_L": self.L + self.per_dim * dim, "U_t": self.t, "U_I": 0.0, "U_T": 0.0}


NONE, LENGTH, SPEED = Units(), Units(L=1), Units(L=1, t=-1)
MASS, SPECIFIC_ENERGY = Units(M=1), Units(L=2, t=-2)
DENSITY, PRESSURE = Units(M=1, per_dim=-1), Units(M=1, L=2, t=-2, per_dim=-1)


@dataclasses.dataclass(frozen=True)
class Dataset:
    """One PartType0 dataset: the state array it comes from, how, its units and description.

    ``form``: "scalar" (as is), "vector" (padded to N x 3), "position" (padded, + Shift),
    "id" (int64), "swift_h" (× :data:`SWIFT_H_PER_GAUSSIAN_H`)."""

    source: str
    units: Units
    description: str
    form: str = "scalar"


#: dataset name → (source array, units, description); the first eight are SWIFT's names
SCHEMA: dict[str, Dataset] = {
    "Coordinates": Dataset("x", LENGTH, "Positions x + Shift (Header/Shift puts the domain at "
                           "[0, BoxSize]; code frame: Coordinates - Shift); unused axes hold Shift",
                           "position"),
    "Velocities": Dataset("vel", SPEED, "Lab-frame 3-velocities v (units of c)", "vector"),
    "Masses": Dataset("nu", MASS, "Baryon numbers nu (conserved); Masses/Densities is the "
                      "particle volume V"),
    "Densities": Dataset("N", DENSITY, "Lab-frame baryon densities N = sum_j nu_j W_ij = gamma n "
                         "(the SPH density of Masses); rest frame: RestFrameDensities"),
    "SmoothingLengths": Dataset("h", LENGTH, "SWIFT smoothing lengths 2 sigma = sqrt(2) h of the "
                                "Gaussian kernel (sigma: its per-axis standard deviation); "
                                "Gaussian width h: GaussianWidths", "swift_h"),
    "InternalEnergies": Dataset("u", SPECIFIC_ENERGY, "Specific internal energies (H - 1)/Gamma "
                                "per unit rest mass (units of c^2)"),
    "Pressures": Dataset("p", PRESSURE, "Pressures P (rest frame)"),
    "ParticleIDs": Dataset("pid", NONE, "Permanent particle ids", "id"),
    "BaryonNumbers": Dataset("nu", MASS, "Baryon numbers nu (= Masses)"),
    "LabDensities": Dataset("N", DENSITY, "Lab-frame baryon densities N (= Densities)"),
    "RestFrameDensities": Dataset("n", DENSITY, "Rest-frame baryon densities n = N/gamma"),
    "GaussianWidths": Dataset("h", LENGTH, "Width h of the Gaussian kernel "
                              "W = (h sqrt(pi))^-d exp(-r^2/h^2) (1/e width; sums cut at 3h)"),
    "LorentzFactors": Dataset("lorentz", NONE, "Lorentz factors gamma"),
    "CanonicalMomenta": Dataset("S", SPEED, "Canonical momenta per baryon S = gamma H v", "vector"),
    "CanonicalEnergies": Dataset("e", SPECIFIC_ENERGY, "Canonical energies per baryon "
                                 "e = gamma H - P/N"),
}
#: the particle-state arrays :func:`write_snapshot` needs (one row per particle)
SOURCES = tuple(dict.fromkeys(d.source for d in SCHEMA.values()))

#: the dataset that holds each state array as the code has it (no SWIFT scaling or shift): what
#: the project's own readers (compare, tools) read
STORED_AS = {"vel": "Velocities", "pid": "ParticleIDs", "nu": "BaryonNumbers", "N": "LabDensities",
             "n": "RestFrameDensities", "h": "GaussianWidths", "p": "Pressures", "u": "InternalEnergies",
             "lorentz": "LorentzFactors", "S": "CanonicalMomenta", "e": "CanonicalEnergies"}


def _ascii(text: str) -> np.bytes_:
    """A fixed-length string attribute, as SWIFT writes them (yt and swiftsimio decode these)."""
    return np.bytes_(str(text).encode("utf-8"))


def _one(value, dtype=np.float64) -> np.ndarray:
    """A length-1 array attribute, as SWIFT writes scalars (swiftsimio reads element 0)."""
    return np.array([value], dtype=dtype)


def _dataset_attrs(units: Units, dim: int, description: str) -> dict[str, Any]:
    """SWIFT's per-dataset unit metadata (the attributes swiftsimio reads)."""
    exps = units.exponents(dim)
    factor = math.prod(UNITS_CGS[u] ** e for u, e in exps.items())
    used = [(u, e) for u, e in exps.items() if e != 0]
    expr = " ".join(f"{u}^{e:g}" for u, e in used) or "dimensionless"
    cgs = " ".join(f"{_CGS_SYMBOLS[u]}^{e:g}" for u, e in used)
    attrs = {f"{u} exponent": _one(e, np.float32) for u, e in exps.items()}
    attrs.update({
        "a-scale exponent": _one(0.0, np.float32), "h-scale exponent": _one(0.0, np.float32),
        "Conversion factor to CGS (not including cosmological corrections)": _one(factor),
        "Conversion factor to physical CGS (including cosmological corrections)": _one(factor),
        "Expression for physical CGS units": _ascii(f"{expr} [ {factor:.10g} {cgs} ]".replace("  ", " ")),
        "Description": _ascii(description),
        "Value stored as physical": _one(1, np.int32),
        "Property can be converted to comoving": _one(1, np.int32),
        "Is Compressed": _one(0, np.int32), "Lossy compression filter": _ascii("None"),
    })
    return attrs


def snapshot_domain(x: np.ndarray, h: np.ndarray, dimension: int, box=None, periodic=None):
    """(Shift, BoxSize), 3 values each, of a snapshot's domain [0, BoxSize] (see module doc).

    ``x`` (N, d) code-frame positions, ``h`` Gaussian widths, ``box`` one (lo, hi) per used axis
    or ``None``, ``periodic`` one bool per used axis."""
    d = int(dimension)
    if not 1 <= d <= 3:
        raise ValueError(f"dimension must be 1, 2 or 3, got {dimension}")
    x = np.asarray(x, dtype=np.float64).reshape(len(x), -1)[:, :d]
    reach = 3.0 * float(np.max(h)) if len(x) else 0.0
    periodic = tuple(bool(p) for p in (periodic or (False,) * d))
    if box is not None and len(box) != d:
        raise ValueError(f"box needs one (lo, hi) per axis ({d}), got {box!r}")
    lo, hi = np.zeros(3), np.ones(3)
    for a in range(d):
        if box is not None:
            lo[a], hi[a] = (float(v) for v in box[a])
        if len(x) and not (periodic[a] and box is not None):
            if box is None or x[:, a].min() < lo[a]:
                lo[a] = x[:, a].min() - reach
            if box is None or x[:, a].max() >= hi[a]:
                hi[a] = x[:, a].max() + reach
        if hi[a] <= lo[a]:  # a single particle without width, or an empty box
            lo[a], hi[a] = lo[a] - 0.5, hi[a] + 0.5
    width = float(np.max(hi[:d] - lo[:d]))
    lo[d:], hi[d:] = -0.5 * width, 0.5 * width
    return 0.0 - lo, hi - lo  # 0.0 - lo: no -0.0 in Shift


def _dataset_array(spec: Dataset, a: np.ndarray, shift: np.ndarray, box: np.ndarray,
                   periodic: tuple) -> np.ndarray:
    if spec.form == "vector":
        return pad3(a)
    if spec.form == "position":
        p = pad3(a)
        shifted = p.astype(np.float64) + shift
        for ax, wrap in enumerate(periodic):
            if wrap:  # keep periodic axes in [0, BoxSize); particles inside are unchanged
                w = np.mod(shifted[:, ax], box[ax])
                shifted[:, ax] = np.where(w >= box[ax], 0.0, w)  # mod(-tiny, L) rounds to L
        return shifted.astype(p.dtype)
    if spec.form == "id":
        return a.astype(np.int64)
    if spec.form == "swift_h":
        return a * SWIFT_H_PER_GAUSSIAN_H
    return a


def _swift_groups(f, *, dimension: int, periodic: tuple, parameters: Mapping[str, Any]) -> None:
    """The SWIFT metadata groups besides Header and PartType0 (units, policy, scheme)."""
    from . import __version__

    for name in ("Units", "InternalCodeUnits"):
        g = f.create_group(name).attrs
        for key, value in UNITS_CGS.items():
            g[_UNIT_NAMES[key]] = _one(value)
    f.create_group("Cosmology").attrs["Cosmological run"] = _one(0, np.int32)
    pol = f.create_group("Policy").attrs
    pol["cosmological integration"], pol["hydro"] = _one(0, np.int32), _one(1, np.int32)
    f.create_group("RuntimePars").attrs["PeriodicBoundariesOn"] = _one(
        int(len(periodic) == 3 and all(periodic)), np.int32)
    hs = f.create_group("HydroScheme").attrs
    hs["Scheme"] = _ascii("SRGSPH: special-relativistic Godunov SPH (Kitajima, Inutsuka & Seno 2025)")
    hs["Kernel function"] = _ascii("Gaussian W = (h sqrt(pi))^-d exp(-r^2/h^2), cut at 3h; "
                                   "SmoothingLengths = sqrt(2) h (SWIFT's 2 sigma)")
    hs["Dimension"] = _one(dimension, np.int32)
    for attr, key in (("Adiabatic index", "gamma_ad"), ("Kernel eta", "eta"), ("CFL parameter", "cfl")):
        if isinstance(parameters.get(key), (int, float)) and not isinstance(parameters.get(key), bool):
            hs[attr] = _one(float(parameters[key]))
    f.create_group("SubgridScheme")
    code = f.create_group("Code").attrs
    code["Code"], code["Code Version"] = _ascii(CODE_NAME), _ascii(__version__)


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
        return int(np.ravel(self.header["NumPart_ThisFile"])[0])

    @property
    def shift(self) -> np.ndarray:
        """Header/Shift: Coordinates = code-frame positions + shift."""
        return np.asarray(self.header.get("Shift", np.zeros(3)), dtype=np.float64)

    @property
    def positions(self) -> np.ndarray:
        """Code-frame positions (N x 3, unused axes 0): Coordinates − Shift."""
        return np.asarray(self.particles["Coordinates"], dtype=np.float64) - self.shift


def write_snapshot(path: str | os.PathLike, *, time: float, step: int, dimension: int, box,
                   scene: str, parameters: Mapping[str, Any], particles: Mapping[str, np.ndarray],
                   periodic=None, extra_header: Mapping[str, Any] | None = None,
                   restart: Mapping[str, Any] | None = None) -> Path:
    """Write one snapshot atomically; returns the final path.

    ``particles`` maps every name of :data:`SOURCES` to an array with one row per particle
    (code-frame positions ``x`` (N, d), velocities ``vel`` (N, vdim), ids ``pid``, baryon numbers
    ``nu``, Gaussian widths ``h``, densities ``N`` (lab) and ``n`` (rest frame), pressures ``p``,
    specific internal energies ``u``, Lorentz factors ``lorentz``, canonical momenta ``S`` and
    energies ``e``); :data:`SCHEMA` turns them into the PartType0 datasets.  ``box``: one
    (lo, hi) per axis or ``None``; ``periodic``: one bool per axis; together they fix the
    domain (:func:`snapshot_domain`).  ``extra_header`` adds attributes to ``Header`` (e.g.
    ``Status``).  ``restart`` = ``{"fields": {name: array}, "attrs": {name: scalar or str}}``
    fills the ``Restart`` group.
    """
    import h5py

    from . import __version__

    missing = [k for k in SOURCES if k not in particles]
    if missing:
        raise ValueError(f"write_snapshot needs particle arrays {', '.join(missing)}")
    state = {k: np.ascontiguousarray(particles[k]) for k in SOURCES}
    n = len(state["x"])
    bad = {k: (len(a) if a.ndim else -1) for k, a in state.items() if not a.ndim or len(a) != n}
    if bad:
        raise ValueError(f"every particle array needs {n} rows (as x); got {bad}")
    d = int(dimension)
    periodic = tuple(bool(p) for p in (periodic or (False,) * d))
    shift, box_size = snapshot_domain(state["x"], state["h"], d, box, periodic)
    datasets = {name: np.ascontiguousarray(_dataset_array(spec, state[spec.source], shift, box_size, periodic))
                for name, spec in SCHEMA.items()}
    counts = np.zeros(PARTICLE_TYPES, dtype=np.int64)
    counts[0] = n

    with atomic_path(path, ".tmp") as tmp:
        with h5py.File(tmp, "w") as f:
            hdr = f.create_group("Header").attrs
            hdr["Code"] = _ascii(SWIFT_CODE)
            hdr["Producer"] = _ascii(CODE_NAME)
            hdr["CodeVersion"] = str(__version__)
            hdr["Scene"] = str(scene)
            hdr["RunName"] = _ascii(scene)
            hdr["Step"] = np.int64(step)
            hdr["Time"] = _one(float(time))
            hdr["Dimension"] = _one(d, np.int32)
            hdr["Redshift"], hdr["Scale-factor"] = _one(0.0), _one(1.0)
            hdr["BoxSize"], hdr["Shift"] = box_size, shift
            hdr["Periodicity"] = np.array([*periodic] + [False] * (3 - d), dtype=np.int32)
            hdr["NumPart_ThisFile"] = counts
            hdr["NumPart_Total"] = (counts & 0xFFFFFFFF).astype(np.uint32)
            hdr["NumPart_Total_HighWord"] = (counts >> 32).astype(np.uint32)
            hdr["MassTable"] = np.zeros(PARTICLE_TYPES)
            hdr["NumFilesPerSnapshot"] = _one(1, np.int32)
            hdr["OutputType"] = _ascii("FullVolume")
            for k, v in flatten_parameters(extra_header or {}).items():
                hdr[k] = v
            _swift_groups(f, dimension=d, periodic=periodic, parameters=parameters)
            par = f.create_group("Parameters").attrs
            for k, v in flatten_parameters(parameters).items():
                par[k] = v
            g = f.create_group("PartType0")
            for name, a in datasets.items():
                ds = g.create_dataset(name, data=a)  # contiguous, uncompressed: fast to write and read
                spec = SCHEMA[name]
                for k, v in _dataset_attrs(spec.units, d, spec.description).items():
                    ds.attrs[k] = v
            if restart is not None:
                r = f.create_group("Restart")
                for k, a in restart["fields"].items():
                    r.create_dataset(k, data=np.ascontiguousarray(a))
                for k, v in restart["attrs"].items():
                    r.attrs[k] = v
    return Path(path)


def _header(attrs) -> dict[str, Any]:
    """Header attributes as Python values, SWIFT's length-1 arrays as scalars."""
    out = {}
    for k, v in attrs.items():
        if isinstance(v, np.ndarray) and v.shape == (1,):
            v = v[0]
        out[k] = _py(v)
    return out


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
                    "header": _header(f["Header"].attrs)}
    except SnapshotError:
        raise
    except (OSError, KeyError, ValueError) as exc:
        raise SnapshotError(f"snapshot {p} is not a readable HDF5 file: {exc}") from exc


def read_snapshot(path: str | os.PathLike, fields: list[str] | None = None) -> Snapshot:
    """Read a snapshot (all ``PartType0`` datasets as stored, or only ``fields``) into memory."""
    import h5py

    p = Path(path)
    if not p.is_file():
        raise SnapshotError(f"snapshot {p} does not exist")
    try:
        with h5py.File(p, "r") as f:
            missing = [g for g in GROUPS if g not in f]
            if missing:
                raise SnapshotError(f"snapshot {p} lacks group(s) {', '.join(missing)}")
            header = _header(f["Header"].attrs)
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
    for k in ("Time", "Step", "Dimension", "NumPart_ThisFile"):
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
