"""The paper, figure by figure and table by table (issue 10).

Draws every figure of the paper our data can make under its number
(``results/paper/figNN_*.png``) and the comparison table (``results/paper/comparison.csv``)
from the workflow's DEM analysis, continuum and DEM-vs-continuum results. It imports
chuteflow, continuum, analysis and compare, and nothing imports it.
"""
