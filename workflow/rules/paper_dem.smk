"""The paper's figures drawn from the DEM and the laws (Figs. 1-3, 16-21) under results/paper/:
thin rules over `python -m reproduce figure`."""
