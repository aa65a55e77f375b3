"""The paper's figures setting the DEM against the continuum (Figs. 5-15) under results/paper/:
thin rules over `python -m reproduce figure`."""
