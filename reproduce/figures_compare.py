"""The paper's figures that set the DEM against the continuum: Figs. 5-15."""

from __future__ import annotations
