"""yt frontend for taichi_srsph snapshots, registered through yt's ``yt.frontends`` entry point.

The snapshots have the SWIFT layout (:mod:`taichi_srsph.io`), so yt's own SWIFT frontend
recognises them; ``yt.load`` imports this module (yt ≥ 4.2 loads every installed entry point of
that group) and prefers this subclass as the more specialised match.  It reads the file as the
SWIFT frontend does, with three differences:

* SWIFT's length-1 array attributes (Time, Dimension, the Units) are read as scalars: yt's SWIFT
  frontend calls ``float()`` on them, which NumPy ≥ 2.4 refuses for arrays;
* the periodicity has an entry per axis, from ``Header/Periodicity`` (the SWIFT frontend gives
  ``Dimension`` entries, which yt's particle index cannot use for 1D and 2D files);
* the smoothing length yt reads is the support radius of its kernel, H = γ_K h_S: the file holds
  SWIFT's h_S = 2σ (Dehnen & Aly 2012 §2.2), and yt cuts its kernels at the smoothing length,
  so without γ_K they would be narrower than the Gaussian by γ_K ≈ 1.8.  γ_K = H/(2σ) is
  computed for yt's kernel (``ds.kernel_name``, default the cubic spline: √3, 1.778, √(10/3) in
  1, 2, 3D) in the file's dimension, so yt's kernel has the Gaussian's second moment.
"""
from __future__ import annotations

import math

import numpy as np
from yt.frontends.swift.api import SwiftDataset
from yt.frontends.swift.io import IOHandlerSwift
from yt.utilities.on_demand_imports import _h5py as h5py

from .io import CODE_NAME

DATASET_TYPE = "taichi_srsph"

#: yt's SPH kernel profiles w(q), q = r/H ≤ 1 (yt/geometry/particle_deposit.pxd; normalisation
#: does not enter γ_K)
YT_KERNELS = {
    "cubic": lambda q: np.where(q <= 0.5, 1 - 6 * q**2 + 6 * q**3, 2 * (1 - q) ** 3),
    "quartic": lambda q: ((1 - q) ** 4 - 5 * np.clip(0.6 - q, 0, None) ** 4
                          + 10 * np.clip(0.2 - q, 0, None) ** 4),
    "quintic": lambda q: ((1 - q) ** 5 - 6 * np.clip(2 / 3 - q, 0, None) ** 5
                          + 15 * np.clip(1 / 3 - q, 0, None) ** 5),
    "wendland2": lambda q: (1 - q) ** 4 * (1 + 4 * q),
    "wendland4": lambda q: (1 - q) ** 6 * (1 + 6 * q + 35 / 3 * q**2),
    "wendland6": lambda q: (1 - q) ** 8 * (1 + 8 * q + 25 * q**2 + 32 * q**3),
}


def support_per_swift_h(kernel: str, dim: int) -> float:
    """γ_K = H/(2σ) of yt's kernel ``kernel`` in ``dim`` dimensions, with σ² = ⟨x²⟩ its per-axis
    variance (Dehnen & Aly 2012 eq. 6 and Table 1): the factor from SWIFT's smoothing length
    h_S = 2σ to the support radius H."""
    if kernel not in YT_KERNELS:
        raise ValueError(f"no support factor for yt kernel {kernel!r}; known: {', '.join(YT_KERNELS)}")
    q = np.linspace(0.0, 1.0, 200001)
    w = YT_KERNELS[kernel](q) * q ** (dim - 1)
    var = _integral(q**2 * w, q) / (dim * _integral(w, q))
    return 1.0 / (2.0 * math.sqrt(var))


def _integral(f: np.ndarray, q: np.ndarray) -> float:
    return float(np.sum((f[1:] + f[:-1]) * np.diff(q)) / 2.0)  # trapezoidal rule


def _decode(value) -> str:
    return value.decode("utf-8") if isinstance(value, bytes) else str(value)


class TaichiSRSPHDataset(SwiftDataset):
    """A taichi_srsph snapshot in yt (see the module docstring)."""

    _suffix = ".h5"

    def __init__(self, filename, dataset_type=DATASET_TYPE, storage_filename=None, units_override=None,
                 unit_system="cgs", default_species_fields=None, kernel_name=None):
        super().__init__(filename, dataset_type=dataset_type, storage_filename=storage_filename,
                         units_override=units_override, unit_system=unit_system,
                         default_species_fields=default_species_fields)
        if kernel_name is not None:
            self.kernel_name = kernel_name

    @property
    def support_per_swift_h(self) -> float:
        """γ_K of the current ``kernel_name`` and dimension (see :func:`support_per_swift_h`)."""
        return support_per_swift_h(self.kernel_name, int(self.dimensionality))

    def _get_info_attributes(self, dataset):
        raw = super()._get_info_attributes(dataset)
        return {k: (v[0] if isinstance(v, np.ndarray) and v.shape == (1,) else v) for k, v in raw.items()}

    def _parse_parameter_file(self):
        super()._parse_parameter_file()
        flags = self.parameters["header"].get("Periodicity", np.zeros(3))
        self._periodicity = tuple(bool(p) for p in np.ravel(flags)[:3])

    @classmethod
    def _is_valid(cls, filename: str, *args, **kwargs) -> bool:
        if cls._missing_load_requirements():
            return False
        try:
            with h5py.File(filename, mode="r") as f:
                return _decode(f["Header"].attrs.get("Producer", "")) == CODE_NAME
        except (OSError, KeyError, TypeError, ValueError):
            return False


class IOHandlerTaichiSRSPH(IOHandlerSwift):
    """SWIFT's reader, with smoothing lengths scaled to the support radius of yt's kernel."""

    _dataset_type = DATASET_TYPE

    def _get_smoothing_length(self, sub_file, pdtype=None, pshape=None):
        return super()._get_smoothing_length(sub_file, pdtype, pshape) * self.ds.support_per_swift_h

    def _read_particle_data_file(self, sub_file, ptf, selector=None):
        data = super()._read_particle_data_file(sub_file, ptf, selector)
        key = (self.ds._sph_ptypes[0], "SmoothingLengths")
        if key in data:
            data[key] = data[key] * self.ds.support_per_swift_h
        return data
