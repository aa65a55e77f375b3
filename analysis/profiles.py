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
from typing import NamedTuple

import numpy as np
import pandas as pd

from .case_files import PROFILE_COLUMNS
from .strip_kernel import strip_moments
from .strips import check_strip_geometry, strip_gather, strip_sums


class _Window(NamedTuple):
    """The flowing disks of a window as (S, N) arrays (snapshots x disks), S = ``n_snap``."""

    y: np.ndarray
    radius: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    stress: np.ndarray | None  # (S, N, 3): LAMMPS virial sxx, syy, sxy
    n_snap: int


class _StripSums(NamedTuple):
    """Per-strip sums over the window of f (area), f (count), f m dv_a, f m dv_a dv_b with
    dv = v - the reference velocity, and f S_ab (None without stress); f is the disk's
    fraction in the strip, m its mass."""

    area: np.ndarray
    count: np.ndarray
    x: np.ndarray
    y: np.ndarray
    xx: np.ndarray
    yy: np.ndarray
    xy: np.ndarray
    stress: list[np.ndarray] | None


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
    window = _window(y, radius, vx, vy, stress, box_length, rho_p)
    ref = _reference_velocity(window)
    if n_strips is None:
        n_strips = n_strips_for(float(np.max(window.y + window.radius)), y0, thickness)
    check_strip_geometry(y0, thickness, n_strips)
    sums_of = _centre_binned_sums if centre_binned else _partial_area_sums
    sums = sums_of(window, y0, thickness, n_strips, ref, rho_p)
    strip_area = box_length * thickness * window.n_snap  # strip area x number of snapshots
    mass_k = rho_p * sums.area
    has_mass = mass_k > 0
    ux, uy, vx_k, vy_k = _strip_velocity(sums, mass_k, has_mass, ref)
    kinetic = _kinetic_stress(sums, mass_k, ux, uy, strip_area)
    contact = _contact_stress(sums, strip_area, n_strips)
    y_lo, y_mid = _strip_heights(y0, thickness, n_strips)
    gdot = _shear_rate(vx_k, y_mid, has_mass, n_strips)
    columns = {"strip": np.arange(n_strips), "y_lo": y_lo, "y_mid": y_mid,
               "phi": sums.area / strip_area, "n_disks": sums.count / window.n_snap,
               "vx": vx_k, "vy": vy_k, "gdot": gdot, **_stress_columns(contact, kinetic)}
    columns.update(_rheology_columns(columns["tau_yx"], columns["P"], gdot, has_mass, rho_p))
    return pd.DataFrame(columns, columns=list(PROFILE_COLUMNS))


def _window(y: np.ndarray, radius: np.ndarray, vx: np.ndarray, vy: np.ndarray,
            stress: np.ndarray | None, box_length: float, rho_p: float) -> _Window:
    """The inputs checked and as (S, N) views (all S snapshots of the window pooled, Sec. II;
    no copies of a window's columns or of a broadcast radius)."""
    y = np.asarray(y, dtype=float)
    if y.size == 0:
        raise ValueError("empty window: no flowing disks in any snapshot")
    if not (np.isfinite(box_length) and box_length > 0):
        raise ValueError(f"box length L must be > 0, got {box_length!r}")
    if not (np.isfinite(rho_p) and rho_p > 0):
        raise ValueError(f"rho_p must be > 0, got {rho_p!r}")
    n_snap = y.shape[0] if y.ndim > 1 else 1
    rows = (-1, y.shape[-1]) if y.ndim > 1 else (1, -1)
    radius = np.broadcast_to(np.asarray(radius, dtype=float), y.shape).reshape(rows)
    y = y.reshape(rows)
    vx = np.asarray(vx, dtype=float)
    vy = np.asarray(vy, dtype=float)
    if not (vx.size == vy.size == y.size):
        raise ValueError(f"vx, vy and y differ in size: {vx.size}, {vy.size}, {y.size}")
    if stress is not None:
        stress = np.asarray(stress, dtype=float)
        if stress.shape[-1] != 3 or stress.size != 3 * y.size:
            raise ValueError(f"stress must be (..., 3) for {y.size} disks, got {stress.shape}")
        stress = stress.reshape(y.shape + (3,))
    return _Window(y, radius, vx.reshape(y.shape), vy.reshape(y.shape), stress, n_snap)


def _reference_velocity(window: _Window) -> tuple[float, float]:
    """The first snapshot's mass-weighted mean velocity, about which the strip moments are
    summed in a single pass (the strip-mean part is removed afterwards). Relative round-off
    of the kinetic stress is ~1e-16 (dv_strip / v')^2, negligible even for v ~ 1e3 and
    v' ~ 1."""
    m0 = window.radius[0] * window.radius[0]
    ref_x = float(np.dot(m0, window.vx[0]) / np.sum(m0))
    ref_y = float(np.dot(m0, window.vy[0]) / np.sum(m0))
    if not (math.isfinite(ref_x) and math.isfinite(ref_y)):
        raise ValueError("disk velocities and radii must be finite")
    return ref_x, ref_y


def _partial_area_sums(window: _Window, y0: float, thickness: float, n_strips: int,
                       ref: tuple[float, float], rho_p: float) -> _StripSums:
    """The strip sums with the exact fraction f of each disk's area in each strip (Sec. II,
    :mod:`analysis.strips`), every sum in one compiled pass (:mod:`analysis.strip_kernel`)."""
    y, radius, vx, vy, stress = window.y, window.radius, window.vx, window.vy, window.stress
    if abs(y.strides[0]) < abs(y.strides[1]):  # column-major window: walk it in memory order
        y, radius, vx, vy = y.T, radius.T, vx.T, vy.T
        stress = stress.transpose(1, 0, 2) if stress is not None else None
    moments, r_min, finite = strip_moments(
        y, radius, vx, vy, stress if stress is not None else np.zeros((0, 0, 3)),
        float(y0), float(thickness), int(n_strips), ref[0], ref[1], float(rho_p))
    if not r_min > 0:
        raise ValueError(f"disk radii must be > 0, smallest is {r_min!r}")
    if not finite:
        raise ValueError("disk positions and radii must be finite")
    return _StripSums(*moments[:7], list(moments[7:]) if stress is not None else None)


def _centre_binned_sums(window: _Window, y0: float, thickness: float, n_strips: int,
                        ref: tuple[float, float], rho_p: float) -> _StripSums:
    """The strip sums with each disk wholly in the strip of its centre (f = 1 there, LAMMPS's
    centre binning; cross-checks of the partial areas of Sec. II only)."""
    y, radius, vx, vy = (a.ravel() for a in (window.y, window.radius, window.vx, window.vy))
    area = math.pi * radius * radius
    mass = rho_p * area
    first = np.floor((y - y0) / thickness).astype(np.intp)
    gather = strip_gather(first, np.ones((y.size, 1)), n_strips)
    dvx = vx - ref[0]
    dvy = vy - ref[1]
    mdvx = mass * dvx
    mdvy = mass * dvy
    stress = None
    if window.stress is not None:
        sums_s = strip_sums(gather, window.stress.reshape(-1, 3))  # one pass for the 3 columns
        stress = [sums_s[:, k] for k in range(3)]
    return _StripSums(
        strip_sums(gather, area), strip_sums(gather, np.ones_like(area)),
        strip_sums(gather, mdvx), strip_sums(gather, mdvy), strip_sums(gather, mdvx * dvx),
        strip_sums(gather, mdvy * dvy), strip_sums(gather, mdvx * dvy), stress)


def _strip_velocity(sums: _StripSums, mass_k: np.ndarray, has_mass: np.ndarray,
                    ref: tuple[float, float]) -> tuple[np.ndarray, ...]:
    """The mass-weighted strip velocity v_k = sum f m v / sum f m (Sec. II) as (u_x, u_y,
    v_x, v_y), u = v_k minus the reference velocity; 0 in strips without disks."""
    safe_mass = np.where(has_mass, mass_k, 1.0)
    ux = np.where(has_mass, sums.x / safe_mass, 0.0)
    uy = np.where(has_mass, sums.y / safe_mass, 0.0)
    vx_k = np.where(has_mass, ux + ref[0], 0.0)
    vy_k = np.where(has_mass, uy + ref[1], 0.0)
    return ux, uy, vx_k, vy_k


def _kinetic_stress(sums: _StripSums, mass_k: np.ndarray, ux: np.ndarray, uy: np.ndarray,
                    strip_area: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """sigma^k_ab = sum f m v'_a v'_b / (S A) with v' = v - v_k (Sec. II) as (xx, yy, xy),
    from sum f m (v - v_k)_a (v - v_k)_b = sum f m dv_a dv_b - M u_a u_b."""
    kin_xx = np.clip(sums.xx - mass_k * ux * ux, 0.0, None) / strip_area
    kin_yy = np.clip(sums.yy - mass_k * uy * uy, 0.0, None) / strip_area
    kin_xy = (sums.xy - mass_k * ux * uy) / strip_area
    return kin_xx, kin_yy, kin_xy


def _contact_stress(sums: _StripSums, strip_area: float,
                    n_strips: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """sigma^c_ab = -sum f S_ab / (S A) (Sec. II; S the LAMMPS virial, sign flipped so that
    compression is positive) as (xx, yy, xy); zeros without stress."""
    if sums.stress is None:
        zeros = np.zeros(n_strips)
        return zeros, zeros, zeros
    con_xx, con_yy, con_xy = (-sk / strip_area for sk in sums.stress)
    return con_xx, con_yy, con_xy


def _strip_heights(y0: float, thickness: float, n_strips: int) -> tuple[np.ndarray, np.ndarray]:
    """The strips' lower edges and mid-heights (strips of ``thickness`` from ``y0``, Sec. II)."""
    y_lo = y0 + thickness * np.arange(n_strips)
    return y_lo, y_lo + 0.5 * thickness


def _shear_rate(vx_k: np.ndarray, y_mid: np.ndarray, has_mass: np.ndarray,
                n_strips: int) -> np.ndarray:
    """gdot = d v_x / d y by central differences over the strips holding disks (Sec. II);
    0 elsewhere, and everywhere when fewer than two strips hold disks."""
    gdot = np.zeros(n_strips)
    occupied = np.nonzero(has_mass)[0]
    if occupied.size >= 2:
        gdot[occupied] = np.gradient(vx_k[occupied], y_mid[occupied])
    return gdot


def _stress_columns(contact: tuple[np.ndarray, ...],
                    kinetic: tuple[np.ndarray, ...]) -> dict[str, np.ndarray]:
    """The stress columns: contact, kinetic and total (their sum) sigma_xx, sigma_yy and
    tau_yx = -sigma_xy (positive for down-slope flow), P = (sigma_xx + sigma_yy) / 2 and
    N1 = sigma_xx - sigma_yy (Sec. II)."""
    con_xx, con_yy, con_xy = contact
    kin_xx, kin_yy, kin_xy = kinetic
    sigma_xx = con_xx + kin_xx
    sigma_yy = con_yy + kin_yy
    tau_yx = -(con_xy + kin_xy)  # granular sigma_xy is compressive-positive; tau = -sigma_xy
    return {"sigma_xx_contact": con_xx, "sigma_yy_contact": con_yy, "tau_yx_contact": -con_xy,
            "sigma_xx_kinetic": kin_xx, "sigma_yy_kinetic": kin_yy, "tau_yx_kinetic": -kin_xy,
            "sigma_xx": sigma_xx, "sigma_yy": sigma_yy, "tau_yx": tau_yx,
            "P": 0.5 * (sigma_xx + sigma_yy), "N1": sigma_xx - sigma_yy}


def _rheology_columns(tau_yx: np.ndarray, pressure: np.ndarray, gdot: np.ndarray,
                      has_mass: np.ndarray, rho_p: float) -> dict[str, np.ndarray]:
    """mu = |tau_yx| / P (Eq. 6), I = |gdot| d / sqrt(P / rho_p) (Eq. 5) and eta = tau_yx /
    gdot, 0 where undefined (P <= 0, or gdot = 0 for eta), and whether all three are defined."""
    p_ok = has_mass & (pressure > 0)
    g_ok = has_mass & (gdot != 0)
    safe_p = np.where(p_ok, pressure, 1.0)
    safe_g = np.where(g_ok, gdot, 1.0)
    return {"mu": np.where(p_ok, np.abs(tau_yx) / safe_p, 0.0),
            "I": np.where(p_ok, np.abs(gdot) / np.sqrt(safe_p / rho_p), 0.0),
            "eta": np.where(g_ok, tau_yx / safe_g, 0.0),
            "rheology_defined": (p_ok & g_ok).astype(int)}
