"""results/paper/comparison.csv: our fits and measured numbers against the paper's."""

from __future__ import annotations
