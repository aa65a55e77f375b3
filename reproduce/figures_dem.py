"""The paper's figures drawn from the DEM (and the laws alone): Figs. 1-3, 16-21."""

from __future__ import annotations
