"""Independent path: our strip profile vs LAMMPS's own chunk/atom bin/1d + fix ave/chunk.

A tiny real 2D granular bed (100 polydisperse disks over a bumpy base, tilted gravity) runs
in ``.venv/bin/lmp`` as a subprocess. LAMMPS bins the flowing disks by centre into strips of
one diameter from y = 0 and averages ``mass`` and ``mass*vx`` over the same 60 snapshots that
go into the dump, so ``<m vx> / <m>`` is its mass-weighted strip velocity.

Shown here: (1) our centre-binned average reproduces LAMMPS's chunk average to round-off (the
dump and the chunk file carry 16 digits); (2) our partial-area profile differs from it in the
bulk by a small measured amount; (3) that difference is the weighting and nothing else: when
the radius used for the area fractions shrinks, the partial-area profile converges to the
chunk profile.
"""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from analysis.layer import h_max_of_snapshots
from analysis.profiles import strip_profile
from analysis.strips import strip_overlaps
from chuteflow.dumps import read_dump

LMP = Path(sys.executable).parent / "lmp"
N_COLS, N_ROWS, L = 10, 10, 10.0
EVERY, N_SNAP, RUN_STEPS, DT = 50, 60, 20000, 2.0e-4
N_BINS = 20

DECK = f"""
units        lj
dimension    2
atom_style   sphere
boundary     p f p
comm_modify  vel yes
read_data    bed.data
set          type 1 density/disc 1.0
set          type 2 density/disc 1.0
group        flow type 1
group        base type 2
pair_style   gran/hooke/history 2.0e4 NULL 50.0 NULL 0.5 1
pair_coeff   * *
neighbor     0.3 bin
neigh_modify delay 0 every 1 check yes exclude type 2 2
fix          integrate flow nve/sphere disc
fix          freeze base freeze
fix          gravity flow gravity 1.0 vector {math.sin(math.radians(25)):.12f} \
{-math.cos(math.radians(25)):.12f} 0.0
fix          2d all enforce2d
timestep     {DT}
thermo       5000
run          {RUN_STEPS}
compute      bins flow chunk/atom bin/1d y 0.0 1.0 bound y 0.0 {N_BINS}.0 discard yes units box
variable     m atom mass
variable     mvx atom mass*vx
fix          prof flow ave/chunk {EVERY} {N_SNAP} {RUN_STEPS + EVERY * N_SNAP} bins v_m v_mvx &
             norm all ave one format " %.16g" file chunks.dat
dump         window all custom {EVERY} window.lammpstrj id type radius x y vx vy omegaz
dump_modify  window time yes sort id format float %.16g
run          {EVERY * N_SNAP}
"""


def _bed_data(path: Path) -> None:
    rng = np.random.default_rng(42)
    lines = ["bumpy bed for the analysis cross-check", ""]
    n_base = int(L // 2)
    n = n_base + N_COLS * N_ROWS
    lines += [f"{n} atoms", "2 atom types", f"0 {L} xlo xhi", "-2 30 ylo yhi",
              "-0.5 0.5 zlo zhi", "", "Atoms # sphere", ""]
    k = 1
    for i in range(n_base):  # frozen base disks, diameter 2, top of the bumps at y = 0
        lines.append(f"{k} 2 2.0 1.0 {2.0 * i + 1.0} -1.0 0.0")
        k += 1
    for j in range(N_ROWS):
        for i in range(N_COLS):
            diameter = rng.uniform(0.9, 1.1)  # wider than the paper's 5 %: no crystal
            x = (i + 0.5 + rng.uniform(-0.2, 0.2)) % L
            lines.append(f"{k} 1 {diameter:.6f} 1.0 {x:.6f} {0.7 + 1.25 * j:.6f} 0.0")
            k += 1
    path.write_text("\n".join(lines) + "\n")


def _read_chunks(path: Path) -> np.ndarray:
    """Last block of a fix ave/chunk file: rows (chunk, coord, count, v_m, v_mvx)."""
    rows = [ln.split() for ln in path.read_text().splitlines() if ln and not ln.startswith("#")]
    n_chunks = int(rows[-N_BINS - 1][1]) if len(rows[-N_BINS - 1]) == 3 else None
    assert n_chunks == N_BINS, rows[-N_BINS - 1]
    return np.array(rows[-N_BINS:], dtype=float)


@pytest.fixture(scope="module")
def lammps_run(tmp_path_factory):
    if not LMP.exists():
        pytest.fail(f"LAMMPS binary not found at {LMP} (the venv must provide lmp)")
    work = tmp_path_factory.mktemp("lmp")
    _bed_data(work / "bed.data")
    (work / "in.check").write_text(DECK)
    proc = subprocess.run([str(LMP), "-in", "in.check", "-log", "log.lammps", "-screen", "none"],
                          cwd=work, capture_output=True, text=True, timeout=120)
    log = (work / "log.lammps").read_text() if (work / "log.lammps").exists() else ""
    assert proc.returncode == 0, log[-2000:] + proc.stderr[-2000:]
    dump = read_dump(work / "window.lammpstrj")
    sampled = dump.timesteps > RUN_STEPS  # ave/chunk samples steps RUN+EVERY .. RUN+60 EVERY
    assert sampled.sum() == N_SNAP
    flow = dump.column("type")[0] == 1
    pick = (np.nonzero(sampled)[0][:, None], np.nonzero(flow)[0][None, :])
    fields = {c: dump.column(c)[pick] for c in ("y", "radius", "vx", "vy")}
    return fields, _read_chunks(work / "chunks.dat")


@pytest.mark.timeout(180)
def test_centre_binned_profile_reproduces_lammps_chunks_to_round_off(lammps_run):
    f, chunks = lammps_run
    ours = strip_profile(f["y"], f["radius"], f["vx"], f["vy"], L, n_strips=N_BINS,
                         centre_binned=True)
    count, mass_avg, mvx_avg = chunks[:, 2], chunks[:, 3], chunks[:, 4]
    occupied = count > 0
    assert occupied.sum() >= 8  # the bed really spans several strips
    np.testing.assert_allclose(ours["n_disks"], count, rtol=1e-5)  # Ncount is printed %g
    lammps_vx = mvx_avg[occupied] / mass_avg[occupied]
    np.testing.assert_allclose(ours["vx"][occupied], lammps_vx, rtol=1e-11, atol=1e-12)
    # and the bed flows with shear, so the comparison is not between zeros
    assert lammps_vx.max() - lammps_vx.min() > 0.1


@pytest.mark.timeout(180)
def test_partial_area_difference_is_small_in_the_bulk_and_is_the_weighting(lammps_run):
    f, chunks = lammps_run
    occupied = chunks[:, 2] > 0
    lammps_vx = np.where(occupied, chunks[:, 4] / np.where(occupied, chunks[:, 3], 1.0), 0.0)
    h = float(h_max_of_snapshots(f["y"], f["radius"]).mean())
    y_mid = np.arange(N_BINS) + 0.5
    bulk = (y_mid >= 0.2 * h) & (y_mid <= 0.8 * h) & occupied
    assert bulk.sum() >= 4

    partial = strip_profile(f["y"], f["radius"], f["vx"], f["vy"], L, n_strips=N_BINS)
    diff = np.abs(partial["vx"].to_numpy() - lammps_vx)[bulk]
    step = np.abs(np.diff(lammps_vx[occupied])).mean()  # velocity change across one strip
    ratio = diff.max() / step
    print(f"\nbulk |v_partial - v_lammps|: max {diff.max():.4g}, mean {diff.mean():.4g}; "
          f"mean velocity step per strip {step:.4g}; ratio {ratio:.3f}")
    assert diff.max() > 1e-6  # partial areas really are a different weighting ...
    assert ratio < 0.5  # ... but the difference is a fraction of one strip's velocity change

    # shrink the radius used for the area fractions: partial -> centre binning (LAMMPS)
    y, r, vx = (f[c].ravel() for c in ("y", "radius", "vx"))
    mass = math.pi * r * r
    errors = []
    scales = (1.0, 0.3, 0.1, 0.01, 1e-7)
    for scale in scales:
        index, frac = strip_overlaps(y, r * scale, 0.0, 1.0, N_BINS)
        w = (frac * mass[:, None]).ravel()
        m_k = np.bincount(index.ravel(), weights=w, minlength=N_BINS)
        p_k = np.bincount(index.ravel(), weights=w * np.repeat(vx, index.shape[1]),
                          minlength=N_BINS)
        v_k = p_k[bulk] / m_k[bulk]
        errors.append(np.abs(v_k - lammps_vx[bulk]).max())
    print("max bulk difference vs weighting radius scale", scales, ":",
          ", ".join(f"{e:.3g}" for e in errors))
    assert errors[0] == pytest.approx(diff.max(), rel=1e-12)
    assert all(a > b for a, b in zip(errors[:-1], errors[1:], strict=True))  # monotone
    assert errors[-1] < 1e-9 * max(1.0, np.abs(lammps_vx).max())  # centre binning recovered
