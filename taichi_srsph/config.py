"""Run configuration: frozen dataclasses with validated ``key=value`` overrides.

:class:`Numerics` holds every choice of the scheme (KIS25 defaults); scene parameters are
declared by each scene with :class:`Param`.  Every value arriving from the command line goes
through :func:`parse_value`, and every out-of-range or unknown value raises
:class:`ConfigError` with a one-line message naming the key and what is allowed.
"""
from __future__ import annotations

import dataclasses
import math
from typing import Any, Sequence


class ConfigError(ValueError):
    """A user-supplied parameter is unknown or invalid (the CLI exits with status 2)."""


@dataclasses.dataclass(frozen=True)
class Param:
    """A typed, validated parameter: ``kind`` is float|int|bool|str, ``choices`` or a range."""

    default: Any
    kind: type
    help: str = ""
    choices: Sequence[Any] | None = None
    lo: float | None = None  # inclusive bounds unless open_lo/open_hi
    hi: float | None = None
    open_lo: bool = False
    open_hi: bool = False

    def allowed(self) -> str:
        if self.choices is not None:
            return "one of " + ", ".join(str(c) for c in self.choices)
        if self.kind is bool:
            return "true or false"
        parts = []
        if self.lo is not None:
            parts.append(f"{'>' if self.open_lo else '>='} {self.lo:g}")
        if self.hi is not None:
            parts.append(f"{'<' if self.open_hi else '<='} {self.hi:g}")
        name = {float: "a number", int: "an integer", str: "a string"}[self.kind]
        return name + (" " + " and ".join(parts) if parts else "")

    def check(self, key: str, value: Any) -> Any:
        """Coerce ``value`` (str from the CLI, or a Python value) and validate it."""
        try:
            value = parse_value(value, self.kind)
        except (TypeError, ValueError):
            raise ConfigError(f"{key}={value!r} is invalid: expected {self.allowed()}") from None
        bad = False
        if self.choices is not None and value not in self.choices:
            bad = True
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            if not math.isfinite(value):
                bad = True
            if self.lo is not None and (value < self.lo or (self.open_lo and value == self.lo)):
                bad = True
            if self.hi is not None and (value > self.hi or (self.open_hi and value == self.hi)):
                bad = True
        if bad:
            raise ConfigError(f"{key}={value!r} is invalid: expected {self.allowed()}")
        return value


def parse_value(value: Any, kind: type) -> Any:
    if kind is bool:
        if isinstance(value, bool):
            return value
        s = str(value).strip().lower()
        if s in ("1", "true", "yes", "on"):
            return True
        if s in ("0", "false", "no", "off"):
            return False
        raise ValueError(value)
    if kind is int:
        if isinstance(value, bool):
            raise ValueError(value)
        if isinstance(value, float):
            if not value.is_integer():
                raise ValueError(value)
            return int(value)
        return int(float(value)) if isinstance(value, str) and "e" in value.lower() else int(value)
    if kind is float:
        if isinstance(value, bool):
            raise ValueError(value)
        return float(value)
    return str(value)


#: Numerics parameters: name → Param (defaults = the paper's choices, KIS25 §6, or the
#: measured choice where the paper is silent; see docs/decisions.md).
NUMERICS = {
    "scheme": Param("godunov", str, "pair terms: godunov (a Riemann problem per pair, KIS25) or standard "
                    "(standard SR SPH: the pair means plus signal-velocity artificial viscosity, Chow & Monaghan "
                    "1997 / Rosswog 2010, positions by leapfrog; riemann, recon, halfstep, predictor, switch, "
                    "dissipation and drift do not apply)", choices=("godunov", "standard")),
    "av_alpha": Param(1.0, float, "scheme=standard: artificial-viscosity coefficient α (K = α/2 of Chow & "
                      "Monaghan 1997)", lo=0.0),
    "av_cond": Param(0.0, float, "scheme=standard: artificial-conductivity coefficient α_u (Price 2008; 0 = "
                     "none, 1 = the published value)", lo=0.0),
    "riemann": Param("exact", str, "pair Riemann solver (registry name)"),
    "riemann_threshold": Param(0.03, float, "riemann=adaptive: a pair whose two linearised waves both change "
                               "ln P by less than this (strength s) gets the closed-form linearised star state, "
                               "the others the exact solver; |Δ ln P*| ≤ 0.22 s² for Γ ≤ 5/3, 0.52 s² at Γ = 2 "
                               "(docs/adaptive_solver.md; 0 = always exact)", lo=0.0, hi=1.0),
    "interp": Param("linear", str, "V²_ij interpolation (KIS25 §2.4)", choices=("linear", "cubic", "mean")),
    "recon": Param("muscl", str, "pair-state reconstruction", choices=("muscl", "first")),
    "halfstep": Param(True, bool, "advance the MUSCL states to t + Δt/2 (2nd order in time)"),
    "predictor": Param("hancock", str, "how halfstep advances the states: I02 shift ±c_sΔt/2 of the sampling "
                       "point, or hancock (Lagrangian SR rates from the gradients)", choices=("shift", "hancock")),
    "dissipation": Param("full", str, "Riemann-solver dissipation per pair: full (KIS25), or balsara: p*, v* "
                         "blended towards the pair means by f = |∇·v|/(|∇·v|+|∇×v|) except across pressure jumps "
                         "(Balsara 1995; not in KIS25; see README khi2d)", choices=("full", "balsara")),
    "drift": Param("trapezoid", str, "position update of the Godunov scheme (scheme=standard: xⁿ⁺¹ = xⁿ + vⁿ⁺¹Δt, leapfrog): "
                   "euler xⁿ⁺¹ = xⁿ + vⁿΔt (KIS25 §5), or trapezoid "
                   "xⁿ⁺¹ = xⁿ + ½(vⁿ + vⁿ⁺¹)Δt (I02's time-centred ẋ; with the half-step states a sound mode "
                   "of frequency ω keeps its amplitude, where euler amplifies it by √(1 + (ωΔt)²/2) per "
                   "step; scene sound1d)",
                   choices=("euler", "trapezoid")),
    "switch": Param("compression", str, "sign of the C_shock monotonicity switch (docs/method.md §3.4)",
                    choices=("compression", "expansion", "both")),
    "interface": Param("midpoint", str, "interface position for MUSCL states", choices=("midpoint", "sstar")),
    "cfl": Param(0.3, float, "Courant number C_CFL", lo=0.0, hi=1.0, open_lo=True),
    "c_smooth": Param(2.0, float, "C_smooth of the smoothing-length sum", lo=1.0, hi=4.0),
    "eta": Param(1.0, float, "η in h = η V*^{1/d}", lo=0.5, hi=2.0),
    "c_shock": Param(3.0, float, "C_shock of the monotonicity switch", lo=0.0),
    "c_cd": Param(1.0, float, "C_cd of the pressure-ratio switch", lo=0.0, open_lo=True),
    "h_iterations": Param(50, int, "maximum smoothing-length iterations at t = 0", lo=1, hi=1000),
    "h_cap": Param(4.0, float, "cap on h in units of the largest initial h (free edges)", lo=1.0),
    "h_max": Param(0.0, float, "cap on h as a length (free edges): h ≤ max(h_cap × largest initial h, h_max); "
                   "a relative cap alone stops a vacuum front at a resolution-independent density, "
                   "so the vacuum scenes set this (0: none)", lo=0.0),
    "dt_signal": Param(False, bool, "also limit Δt by the particle speed |v| (not in KIS25)"),
    "dt_frame": Param("lab", str, "Courant speed: lab = c_s (KIS25); comoving = sound speed relative to "
                      "the particle + neighbour approach speed (1D only)", choices=("lab", "comoving")),
    "pair_block": Param(262144, int, "slots per block of the pair pass: the pair list holds one block's pairs "
                        "(and those of its lower neighbours) at a time; the forces are the same bit for bit "
                        "for every value (0 = one block)", lo=0),
    "precision": Param("f64", str, "floating-point precision", choices=("f32", "f64")),
    "arch": Param("cpu", str, "Taichi backend", choices=("cpu", "cuda", "vulkan", "auto")),
}


@dataclasses.dataclass(frozen=True)
class Numerics:
    """The scheme's choices; build with :func:`numerics_from` to validate."""

    scheme: str = "godunov"
    av_alpha: float = 1.0
    av_cond: float = 0.0
    riemann: str = "exact"
    riemann_threshold: float = 0.03
    interp: str = "linear"
    recon: str = "muscl"
    halfstep: bool = True
    predictor: str = "hancock"
    dissipation: str = "full"
    drift: str = "trapezoid"
    switch: str = "compression"
    interface: str = "midpoint"
    cfl: float = 0.3
    c_smooth: float = 2.0
    eta: float = 1.0
    c_shock: float = 3.0
    c_cd: float = 1.0
    h_iterations: int = 50
    h_cap: float = 4.0
    h_max: float = 0.0
    dt_signal: bool = False
    dt_frame: str = "lab"
    pair_block: int = 262144
    precision: str = "f64"
    arch: str = "cpu"

    def as_dict(self) -> dict:
        return dataclasses.asdict(self)

    def h_limit(self, h_initial_max: float) -> float:
        """The largest h any particle may take: max(h_cap × largest initial h, h_max)."""
        return max(self.h_cap * h_initial_max, self.h_max)


def numerics_from(values: dict) -> Numerics:
    out = {}
    for key, value in values.items():
        out[key] = NUMERICS[key].check(key, value)
    if "riemann" in out:
        from . import riemann

        if out["riemann"] not in riemann.SOLVERS:
            raise ConfigError(f"riemann={out['riemann']!r} is invalid: expected one of "
                              + ", ".join(sorted(riemann.SOLVERS)))
    return Numerics(**out)


def split_overrides(overrides: dict, scene_params: dict) -> tuple[dict, dict]:
    """Split ``key → value`` into (scene, numerics), refusing unknown keys."""
    scene, numerics = {}, {}
    for key, value in overrides.items():
        if key in scene_params:
            scene[key] = scene_params[key].check(key, value)
        elif key in NUMERICS:
            numerics[key] = value
        else:
            allowed = sorted(set(scene_params) | set(NUMERICS))
            raise ConfigError(f"unknown parameter {key!r}; allowed: {', '.join(allowed)}")
    return scene, numerics


def parse_set_args(items: Sequence[str]) -> dict:
    """``["a=1", "b=x"]`` → ``{"a": "1", "b": "x"}``; malformed items raise ConfigError."""
    out = {}
    for item in items:
        if "=" not in item or not item.split("=", 1)[0].strip():
            raise ConfigError(f"--set expects key=value, got {item!r}")
        key, value = item.split("=", 1)
        out[key.strip()] = value.strip()
    return out
