"""Reynolds number of the flowing layer, Re = rho_avg v_avg h / eta_avg (Section V, Fig. 18)."""

from __future__ import annotations


def reynolds_number(rho_avg: float, v_avg: float, h: float, eta_avg: float) -> float:
    """Re from bulk-averaged density rho_avg = rho_p phi_bulk and viscosity eta_avg.

    ``v_avg`` is averaged over the whole layer; ``h`` is h_max or h_bulk (both reported).
    Dimensionless inputs (rho_p, sqrt(g d), d, rho_p sqrt(g d^3)).
    """
    if not eta_avg > 0:
        raise ValueError(f"bulk viscosity must be > 0 for a Reynolds number, got {eta_avg}")
    if not (rho_avg > 0 and h > 0):
        raise ValueError(f"need rho_avg > 0 and h > 0, got rho_avg={rho_avg}, h={h}")
    return float(rho_avg * v_avg * h / eta_avg)
