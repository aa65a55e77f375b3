"""Definitions several packages share, each stated once (read from the paper's table where
the paper gives them)."""

from __future__ import annotations

from .paper import band, paper_values

#: The bulk band, as fractions of the layer height: the DEM bulk averages (Sec. II) and the
#: continuum's bulk I (Algorithm 1); the paper gives both as [0.2, 0.8].
BULK_BAND: tuple[float, float] = band("dem")
CONTINUUM_BULK_BAND: tuple[float, float] = band("continuum")

#: Snapshots averaged per reported profile (Sec. II: 60, 0.1 apart: the last 6 time units).
SNAPSHOTS_PER_WINDOW: int = int(paper_values()["dem"]["snapshots_per_average"])
