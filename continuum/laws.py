# ruff: noqa: E741  (I is the paper's inertial number)
"""The law registry: one entry per constitutive law, read by everything that switches on a
law's name.

An entry (:class:`Law`) holds the law's name, its kind (``mu`` friction, ``phi`` solids
fraction, ``n1`` normal-stress ratio), the function of I and its derivative (from
:mod:`continuum.rheology`), the parameter names, the domain the continuum accepts, the start
values and bounds of its fit, and its plot style. Readers: the scene validation
(``effects.rheology``), the parameter tables (:mod:`continuum.parameters`), the solver's
closure, the fits (``analysis.fits``), the rheology figure and the report's fit table.

Adding a law is one entry here (and its functions in :mod:`continuum.rheology`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np

from . import rheology

KINDS = ("mu", "phi", "n1")

#: The domain of one parameter: (key, test of the parameter row, the allowed range as text).
DomainRule = tuple[str, Callable[[Mapping[str, float]], bool], str]


class LawDomainError(ValueError):
    """Parameters outside a law's domain; ``key`` is the first bad parameter (None when the
    law's own check refuses the row as a whole)."""

    def __init__(self, message: str, key: str | None = None) -> None:
        super().__init__(message)
        self.key = key


def _no_bounds(x: np.ndarray, y: np.ndarray) -> tuple:
    return (-np.inf, np.inf)


@dataclass(frozen=True)
class Law:
    """One constitutive law and everything its consumers need (see the module docstring)."""

    name: str
    kind: str
    title: str  # one line for tables and reports, with the paper's equation or table
    short: str  # the name in fit messages (e.g. "MK")
    function: Callable[..., np.ndarray]  # f(I, **params)
    derivative: Callable[..., np.ndarray]  # df/dI(I, **params)
    parameters: tuple[str, ...]
    domain: tuple[DomainRule, ...] = ()
    check: Callable[[Mapping[str, float]], None] | None = None  # raises ValueError
    optional: Mapping[str, float] = field(default_factory=dict)  # key -> default
    #: f(I, **params) as the DEM data are binned (the fits and the figure; default function)
    data_curve: Callable[..., np.ndarray] | None = None
    #: fit start values from the data arrays (I, values of this kind); None: kind's own fit
    fit_start: Callable[[np.ndarray, np.ndarray], list[float]] | None = None
    fit_bounds: Callable[[np.ndarray, np.ndarray], tuple] = _no_bounds
    fit_label: str = ""
    fit_max_theta: float | None = None  # fitted (and drawn) up to this angle only
    colour: str = "tab:gray"

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"law {self.name!r}: kind {self.kind!r} is not one of "
                             f"{', '.join(KINDS)}")

    def curve(self, I: np.ndarray, params: Mapping[str, float]) -> np.ndarray:
        """The law at ``I`` as the DEM data are binned (fits, figures)."""
        evaluate = self.data_curve or self.function
        return evaluate(I, **{k: params[k] for k in (*self.parameters, *self.optional)
                              if k in params})

    def violations(self, params: Mapping[str, float]) -> list[DomainRule]:
        """The domain rules ``params`` break (the law's own ``check`` aside)."""
        return [rule for rule in self.domain if not rule[1](params)]

    def check_domain(self, params: Mapping[str, float]) -> None:
        """Raise :class:`LawDomainError` naming the first parameter outside the domain."""
        if self.check is not None:
            try:
                self.check(params)
            except ValueError as err:
                raise LawDomainError(str(err)) from None
        for key, _, allowed in self.violations(params):
            raise LawDomainError(f"{key} = {params[key]:g}: outside the {self.name} law's "
                                 f"domain (needs {allowed})", key)


def _n1_check(p: Mapping[str, float]) -> None:
    rheology.validate_n1_parameters(p["A"], p["B"], p["C"], p["K"], p.get("I_star", 0.1))


def _n1_literal(I, A, B, C, K, I_star=0.1):
    """f(I) with the paper's literal switch at I* (Eq. 13), as the DEM data are binned."""
    return rheology.n1_ratio(I, A, B, C, K, I_star=I_star, continuous=False)


#: The registry, in the order fits are written and laws are listed.
LAWS: dict[str, Law] = {law.name: law for law in (
    Law(name="linear", kind="mu", title="linear mu(I) = tan(theta_r) + b I (Fig. 3a)",
        short="linear", function=rheology.mu_linear, derivative=rheology.dmu_linear_dI,
        parameters=("tan_theta_r", "b"),
        domain=(("tan_theta_r", lambda p: p["tan_theta_r"] >= 0, "tan_theta_r >= 0"),
                ("b", lambda p: p["b"] > 0, "b > 0 (mu grows with I)")),
        fit_start=lambda x, y: [float(y.min()), 1.0], fit_label="linear mu(I)",
        fit_max_theta=28.0, colour="tab:red"),
    Law(name="jfp", kind="mu", title="JFP mu(I) (Table I)", short="JFP",
        function=rheology.mu_jfp, derivative=rheology.dmu_jfp_dI,
        parameters=("mu_s", "mu_m", "I0"),
        domain=(("mu_s", lambda p: p["mu_s"] >= 0, "mu_s >= 0"),
                ("mu_m", lambda p: p["mu_m"] > p["mu_s"], "mu_m > mu_s (mu grows with I)"),
                ("I0", lambda p: p["I0"] > 0, "I0 > 0")),
        fit_start=lambda x, y: [float(y.min()), float(y.max()), 0.3],
        fit_bounds=lambda x, y: ([-np.inf, -np.inf, 1e-6], [np.inf, np.inf, np.inf]),
        fit_label="JFP", colour="tab:blue"),
    Law(name="mk", kind="mu", title="MK mu(I) (Table II)", short="MK",
        function=rheology.mu_mk, derivative=rheology.dmu_mk_dI,
        parameters=("mu_s", "c1", "c2", "I0"),
        domain=(("mu_s", lambda p: p["mu_s"] >= 0, "mu_s >= 0"),
                ("c1", lambda p: p["c1"] > 0, "c1 > 0 (mu grows from I = 0)"),
                ("I0", lambda p: p["I0"] > 0, "I0 > 0")),
        fit_start=lambda x, y: [float(y.min()), float(y.max() - y.min()), 0.1, 0.3],
        fit_bounds=lambda x, y: ([-np.inf, -np.inf, -np.inf, 1e-6],
                                 [np.inf, np.inf, np.inf, np.inf]),
        fit_label="MK", colour="tab:green"),
    Law(name="dilatancy", kind="phi", title="dilatancy phi(I) = phi_max - a I^alpha (Table III)",
        short="dilatancy", function=rheology.phi_dilatancy,
        derivative=rheology.dphi_dilatancy_dI, parameters=("phi_max", "a", "alpha"),
        domain=(("phi_max", lambda p: 0 < p["phi_max"] <= 1, "0 < phi_max <= 1"),
                ("a", lambda p: p["a"] >= 0, "a >= 0 (phi falls with I)"),
                ("alpha", lambda p: p["alpha"] > 0, "alpha > 0")),
        fit_start=lambda x, y: [float(y.max()) + 0.01, 0.3, 1.0],
        fit_bounds=lambda x, y: ([0.0, -np.inf, 1e-3], [1.0, np.inf, 10.0]),
        fit_label="dilatancy", colour="tab:green"),
    Law(name="normal_stress_difference", kind="n1", title="N1/P = f(I) (Table IV)",
        short="N1", function=rheology.n1_ratio, derivative=rheology.dn1_ratio_dI,
        parameters=("A", "B", "C", "K"), check=_n1_check, optional={"I_star": 0.1},
        data_curve=_n1_literal, colour="tab:green"),
)}


def get_law(name: str) -> Law:
    """The registry entry of ``name``; ValueError listing the known laws if there is none."""
    try:
        return LAWS[name]
    except KeyError:
        raise ValueError(f"unknown law '{name}'; known laws: {', '.join(LAWS)}") from None


def law_names(kind: str | None = None) -> tuple[str, ...]:
    """The registered laws (of ``kind``), in registry order."""
    return tuple(name for name, law in LAWS.items() if kind is None or law.kind == kind)
