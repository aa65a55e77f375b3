"""Exact partial area of disks inside horizontal strips (Section II of the paper).

A disk of centre height ``y`` and radius ``r`` cut by the horizontal line ``y = b`` has the
area below the line ``r^2 [G(u) + pi/2]`` with ``u = clip((b - y) / r, -1, 1)`` and
``G(u) = arcsin(u) + u sqrt(1 - u^2)`` (closed form of a circular segment). The fraction of
the disk between two lines ``b0 < b1`` is therefore ``(G(u1) - G(u0)) / pi``.

Two entry points:

* :func:`strip_area_fractions` -- dense ``(..., n_strips)`` fractions for arbitrary strip
  edges; simple, used by tests and small problems.
* :func:`strip_overlaps` -- sparse form for uniform strips: for each disk only the few strips
  it can touch, as ``(strip index, fraction)`` arrays of shape ``(P, m)``; this is what the
  profile code sums with one sparse gather (``strip_gather``, ``strip_sums``; no Python loop
  over particles).
"""

from __future__ import annotations

import math

import numpy as np
from scipy import sparse

_HALF_PI = 0.5 * math.pi


def _segment_g(u: np.ndarray) -> np.ndarray:
    """G(u) = arcsin(u) + u sqrt(1 - u^2) for u already clipped to [-1, 1]."""
    return np.arcsin(u) + u * np.sqrt(1.0 - u * u)


def check_strip_geometry(y0: float, thickness: float, n_strips: int) -> None:
    """Reject unusable strip definitions with a message naming the parameter."""
    if not np.isfinite(y0):
        raise ValueError(f"strip origin y0 must be finite, got {y0!r}")
    if not (np.isfinite(thickness) and thickness > 0):
        raise ValueError(f"strip thickness must be > 0 (in d), got {thickness!r}")
    if int(n_strips) != n_strips or n_strips < 1:
        raise ValueError(f"number of strips must be an integer >= 1, got {n_strips!r}")


def strip_area_fractions(y: np.ndarray, radius: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """Fraction of each disk's area lying between consecutive ``edges`` (closed form).

    ``y`` and ``radius`` broadcast together (any shape, e.g. snapshots x particles);
    ``edges`` is increasing with length ``n_strips + 1``. Returns ``shape + (n_strips,)``.
    Fractions of a disk sum to 1 when the edges span the disk.
    """
    y = np.asarray(y, dtype=float)
    radius = np.asarray(radius, dtype=float)
    edges = np.asarray(edges, dtype=float)
    if edges.ndim != 1 or edges.size < 2:
        raise ValueError("edges must be a 1-D array of at least two strip boundaries")
    if np.any(np.diff(edges) <= 0):
        raise ValueError("strip edges must be strictly increasing (strips thinner than zero)")
    if np.any(radius <= 0):
        raise ValueError("disk radii must be > 0")
    u = np.clip((edges - y[..., None]) / radius[..., None], -1.0, 1.0)
    g = _segment_g(u)
    return np.diff(g, axis=-1) / math.pi


def overlap_fractions(
    y: np.ndarray, radius: np.ndarray, y0: float, thickness: float
) -> tuple[np.ndarray, np.ndarray]:
    """Partial-area fractions of each disk in the ``m`` consecutive strips it can touch.

    Returns ``(first, fractions)``: ``first[i]`` is the (unbounded) index of the strip holding
    disk i's lowest point and ``fractions[i, j]`` its area fraction in strip ``first[i] + j``,
    ``m = ceil(2 r_max / t) + 1``. Rows sum to 1 to round-off.
    """
    y = np.ascontiguousarray(y, dtype=float).ravel()
    radius = np.ascontiguousarray(radius, dtype=float).ravel()
    if y.shape != radius.shape:
        raise ValueError(f"y and radius differ in size: {y.size} vs {radius.size}")
    if y.size == 0:
        return np.zeros(0, dtype=np.intp), np.zeros((0, 1))
    r_min = float(radius.min())
    if not r_min > 0:
        raise ValueError(f"disk radii must be > 0, smallest is {r_min!r}")
    m = int(math.ceil(2.0 * float(radius.max()) / thickness)) + 1
    # (in-place arithmetic throughout: this is the hot loop of every profile)
    first = y - radius
    first -= y0
    first *= 1.0 / thickness
    np.floor(first, out=first)  # strip holding the disk's lowest point
    step = thickness / radius  # strip thickness in units of the radius
    base = first * step  # u = (boundary - y) / r at the lower boundary of strip `first`
    base += (y0 - y) / radius
    # g at the lower boundary of strip `first` is -pi/2 (boundary below the disk); the
    # boundary above strip `first + m - 1` lies above the disk top, g = +pi/2.
    fractions = np.empty((y.size, m))
    g_prev = np.full(y.size, -_HALF_PI)
    u = np.empty(y.size)
    g = np.empty(y.size)
    root = np.empty(y.size)
    for j in range(1, m):  # loop over the <= 3 boundaries a disk can cross, not particles
        np.add(base, step, out=base)
        np.clip(base, -1.0, 1.0, out=u)
        # g = arcsin(u) + u sqrt(1 - u^2)
        np.multiply(u, u, out=root)
        np.subtract(1.0, root, out=root)
        np.sqrt(root, out=root)
        root *= u
        np.arcsin(u, out=g)
        g += root
        np.subtract(g, g_prev, out=fractions[:, j - 1])
        g, g_prev = g_prev, g
    np.subtract(_HALF_PI, g_prev, out=fractions[:, m - 1])
    fractions *= 1.0 / math.pi
    return first.astype(np.intp), fractions


def strip_overlaps(
    y: np.ndarray, radius: np.ndarray, y0: float, thickness: float, n_strips: int
) -> tuple[np.ndarray, np.ndarray]:
    """Sparse partial-area fractions for uniform strips ``[y0 + k t, y0 + (k+1) t)``.

    Returns ``(index, fraction)`` of shape ``(P, m)`` for flat inputs of length ``P``, where
    ``m = ceil(2 r_max / t) + 1`` is the most strips one disk can touch. Entries that fall
    outside ``0 <= index < n_strips`` have fraction 0 and index clamped into range, so the
    result can go straight into ``np.bincount``. Area outside the strip range is dropped
    (it is not in any strip); callers that need it can compare row sums with 1.
    """
    check_strip_geometry(y0, thickness, n_strips)
    first, fractions = overlap_fractions(y, radius, y0, thickness)
    index = first[:, None] + np.arange(fractions.shape[1], dtype=np.intp)
    outside = (index < 0) | (index >= n_strips)
    if outside.any():
        fractions[outside] = 0.0
        np.clip(index, 0, n_strips - 1, out=index)
    return index, fractions


def strip_gather(first: np.ndarray, fractions: np.ndarray, n_strips: int) -> sparse.csc_matrix:
    """Sparse ``(n_strips + padding) x particles`` matrix of the fractions; see strip_sums.

    Built without sorting (one CSC column per disk, ``m`` entries each); disks outside the
    strip range land in padding rows that :func:`strip_sums` drops.
    """
    n_part, m = fractions.shape
    pad = m  # pad bins below and above so that out-of-range disks need no masking
    # 32-bit indices halve the index traffic of every mat-vec (fine below 7e8 disks)
    itype = np.int32 if m * n_part < np.iinfo(np.int32).max else np.int64
    rows = np.clip(first + pad, 0, n_strips + pad).astype(itype)
    index = (rows[:, None] + np.arange(m, dtype=itype)).ravel()
    gather = sparse.csc_matrix(
        (fractions.ravel(), index, np.arange(0, m * n_part + 1, m, dtype=itype)),
        shape=(n_strips + 2 * pad + m, n_part),
        copy=False,
    )
    gather.strip_range = (pad, pad + n_strips)  # type: ignore[attr-defined]
    return gather


def strip_sums(gather: sparse.csc_matrix, values: np.ndarray) -> np.ndarray:
    """``out[k] = sum_i f_ik values[i]`` for one per-disk quantity (one sparse mat-vec)."""
    lo, hi = gather.strip_range  # type: ignore[attr-defined]
    return (gather @ np.ascontiguousarray(values, dtype=float))[lo:hi]
