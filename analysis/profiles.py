"""Strip-averaged profiles over one window of snapshots (Sections II and III of the paper).

Every disk is credited to each strip with the exact fraction of its area inside the strip
(:mod:`analysis.strips`). Over a window of S snapshots (60 in the paper) and strips of area
``A = L t``:

* solids fraction   ``phi_k = sum f pi r^2 / (S A)``
* velocity          ``v_k = sum f m v / sum f m``                    (mass weighted)
* shear rate        ``gdot = d v_x / d y``                           (central differences)
* contact stress    ``sigma^c_ab = -sum f S_ab / (S A)``             (S = LAMMPS virial, 2D
  pressure x area; sign flipped so compression is positive)
* kinetic stress    ``sigma^k_ab = sum f m v'_a v'_b / (S A)``       with ``v' = v - v_k``,
  the fluctuation about the strip's window-mean velocity (not LAMMPS's full-velocity term)
* ``P = (sigma_xx + sigma_yy) / 2``, ``N1 = sigma_xx - sigma_yy``, shear stress
  ``tau_yx = -sigma_xy`` (positive for down-slope flow), ``mu = |tau_yx| / P`` (Eq. 6),
  ``I = |gdot| d / sqrt(P / rho_p)`` (Eq. 5), ``eta = tau_yx / gdot``.

Units: d = g = rho_p = 1 unless ``rho_p`` is given.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from .strip_kernel import strip_moments
from .strips import check_strip_geometry, strip_gather, strip_sums

#: Column order of a profile table (units in analysis/OUTPUTS.md).
PROFILE_COLUMNS = (
    "strip", "y_lo", "y_mid", "phi", "n_disks", "vx", "vy", "gdot",
    "sigma_xx_contact", "sigma_yy_contact", "tau_yx_contact",
    "sigma_xx_kinetic", "sigma_yy_kinetic", "tau_yx_kinetic",
    "sigma_xx", "sigma_yy", "tau_yx", "P", "N1", "mu", "I", "eta", "rheology_defined",
)  # fmt: skip


def n_strips_for(top: float, y0: float, thickness: float) -> int:
    """Number of strips from ``y0`` needed to reach height ``top``."""
    check_strip_geometry(y0, thickness, 1)
    return max(1, int(math.ceil((top - y0) / thickness)))


def strip_profile(
    y: np.ndarray,
    radius: np.ndarray,
    vx: np.ndarray,
    vy: np.ndarray,
    box_length: float,
    stress: np.ndarray | None = None,
    *,
    y0: float = 0.0,
    thickness: float = 1.0,
    n_strips: int | None = None,
    rho_p: float = 1.0,
    centre_binned: bool = False,
) -> pd.DataFrame:
    """Window-averaged strip profile of the flowing disks.

    ``y, radius, vx, vy`` have shape ``(S, N)`` (snapshots x flowing disks; any shape works,
    all snapshots of the window are pooled). ``stress`` is ``(..., 3)`` holding the LAMMPS
    per-atom virial ``sxx, syy, sxy`` or None (then the contact columns are 0).
    ``centre_binned=True`` replaces the partial areas by centre binning (LAMMPS's way), for
    cross-checks only. Returns a DataFrame with :data:`PROFILE_COLUMNS`.
    """
    y = np.asarray(y, dtype=float)
    if y.size == 0:
        raise ValueError("empty window: no flowing disks in any snapshot")
    if not (np.isfinite(box_length) and box_length > 0):
        raise ValueError(f"box length L must be > 0, got {box_length!r}")
    if not (np.isfinite(rho_p) and rho_p > 0):
        raise ValueError(f"rho_p must be > 0, got {rho_p!r}")
    n_snap = y.shape[0] if y.ndim > 1 else 1
    # (S, N) views of the inputs (no copies of a window's columns or of a broadcast radius)
    rows = (-1, y.shape[-1]) if y.ndim > 1 else (1, -1)
    radius = np.broadcast_to(np.asarray(radius, dtype=float), y.shape).reshape(rows)
    y = y.reshape(rows)
    vx = np.asarray(vx, dtype=float)
    vy = np.asarray(vy, dtype=float)
    if not (vx.size == vy.size == y.size):
        raise ValueError(f"vx, vy and y differ in size: {vx.size}, {vy.size}, {y.size}")
    vx = vx.reshape(y.shape)
    vy = vy.reshape(y.shape)
    if stress is not None:
        stress = np.asarray(stress, dtype=float)
        if stress.shape[-1] != 3 or stress.size != 3 * y.size:
            raise ValueError(f"stress must be (..., 3) for {y.size} disks, got {stress.shape}")
        stress = stress.reshape(y.shape + (3,))
    # Raw moments about one reference velocity (the first snapshot's mass-weighted mean) in a
    # single pass; the strip-mean part is removed below. Relative round-off of the kinetic
    # stress is ~1e-16 (dv_strip / v')^2, negligible even for v ~ 1e3 and v' ~ 1.
    m0 = radius[0] * radius[0]
    ref_x = float(np.dot(m0, vx[0]) / np.sum(m0))
    ref_y = float(np.dot(m0, vy[0]) / np.sum(m0))
    if not (math.isfinite(ref_x) and math.isfinite(ref_y)):
        raise ValueError("disk velocities and radii must be finite")
    if n_strips is None:
        n_strips = n_strips_for(float(np.max(y + radius)), y0, thickness)
    check_strip_geometry(y0, thickness, n_strips)

    if centre_binned:
        y, radius, vx, vy = (a.ravel() for a in (y, radius, vx, vy))
        area = math.pi * radius * radius
        mass = rho_p * area
        first = np.floor((y - y0) / thickness).astype(np.intp)
        frac = np.ones((y.size, 1))
        gather = strip_gather(first, frac, n_strips)
        dvx = vx - ref_x
        dvy = vy - ref_y
        mdvx = mass * dvx
        mdvy = mass * dvy
        area_k = strip_sums(gather, area)
        count_k = strip_sums(gather, np.ones_like(area))
        sum_x, sum_y = strip_sums(gather, mdvx), strip_sums(gather, mdvy)
        sum_xx, sum_yy = strip_sums(gather, mdvx * dvx), strip_sums(gather, mdvy * dvy)
        sum_xy = strip_sums(gather, mdvx * dvy)
        if stress is not None:
            sums_s = strip_sums(gather, stress.reshape(-1, 3))  # one pass for the 3 columns
            sum_s = [sums_s[:, k] for k in range(3)]
    else:
        # exact partial areas, every strip sum in one compiled pass (strip_kernel.py)
        if abs(y.strides[0]) < abs(y.strides[1]):  # column-major window: walk it in memory order
            y, radius, vx, vy = y.T, radius.T, vx.T, vy.T
            stress = stress.transpose(1, 0, 2) if stress is not None else None
        moments, r_min, finite = strip_moments(
            y, radius, vx, vy, stress if stress is not None else np.zeros((0, 0, 3)),
            float(y0), float(thickness), int(n_strips), ref_x, ref_y, float(rho_p))
        if not r_min > 0:
            raise ValueError(f"disk radii must be > 0, smallest is {r_min!r}")
        if not finite:
            raise ValueError("disk positions and radii must be finite")
        (area_k, count_k, sum_x, sum_y, sum_xx, sum_yy, sum_xy) = moments[:7]
        sum_s = list(moments[7:])
    strip_area = box_length * thickness * n_snap  # strip area x number of snapshots
    mass_k = rho_p * area_k
    has_mass = mass_k > 0
    safe_mass = np.where(has_mass, mass_k, 1.0)
    ux = np.where(has_mass, sum_x / safe_mass, 0.0)  # strip mean minus reference
    uy = np.where(has_mass, sum_y / safe_mass, 0.0)
    vx_k = np.where(has_mass, ux + ref_x, 0.0)
    vy_k = np.where(has_mass, uy + ref_y, 0.0)
    # sum f m (v - v_k)_a (v - v_k)_b = sum f m dv_a dv_b - M u_a u_b
    kin_xx = np.clip(sum_xx - mass_k * ux * ux, 0.0, None) / strip_area
    kin_yy = np.clip(sum_yy - mass_k * uy * uy, 0.0, None) / strip_area
    kin_xy = (sum_xy - mass_k * ux * uy) / strip_area
    if stress is not None:
        con_xx, con_yy, con_xy = (-sk / strip_area for sk in sum_s)
    else:
        con_xx = con_yy = con_xy = np.zeros(n_strips)
    sigma_xx = con_xx + kin_xx
    sigma_yy = con_yy + kin_yy
    tau_yx = -(con_xy + kin_xy)  # granular sigma_xy is compressive-positive; tau = -sigma_xy
    pressure = 0.5 * (sigma_xx + sigma_yy)

    y_lo = y0 + thickness * np.arange(n_strips)
    y_mid = y_lo + 0.5 * thickness
    gdot = np.zeros(n_strips)
    occupied = np.nonzero(has_mass)[0]
    if occupied.size >= 2:
        gdot[occupied] = np.gradient(vx_k[occupied], y_mid[occupied])
    p_ok = has_mass & (pressure > 0)
    g_ok = has_mass & (gdot != 0)
    defined = p_ok & g_ok
    safe_p = np.where(p_ok, pressure, 1.0)
    safe_g = np.where(g_ok, gdot, 1.0)
    mu = np.where(p_ok, np.abs(tau_yx) / safe_p, 0.0)
    inertial = np.where(p_ok, np.abs(gdot) / np.sqrt(safe_p / rho_p), 0.0)
    eta = np.where(g_ok, tau_yx / safe_g, 0.0)
    return pd.DataFrame(
        {
            "strip": np.arange(n_strips),
            "y_lo": y_lo,
            "y_mid": y_mid,
            "phi": area_k / strip_area,
            "n_disks": count_k / n_snap,
            "vx": vx_k,
            "vy": vy_k,
            "gdot": gdot,
            "sigma_xx_contact": con_xx,
            "sigma_yy_contact": con_yy,
            "tau_yx_contact": -con_xy,
            "sigma_xx_kinetic": kin_xx,
            "sigma_yy_kinetic": kin_yy,
            "tau_yx_kinetic": -kin_xy,
            "sigma_xx": sigma_xx,
            "sigma_yy": sigma_yy,
            "tau_yx": tau_yx,
            "P": pressure,
            "N1": sigma_xx - sigma_yy,
            "mu": mu,
            "I": inertial,
            "eta": eta,
            "rheology_defined": defined.astype(int),
        },
        columns=list(PROFILE_COLUMNS),
    )
