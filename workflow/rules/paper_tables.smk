"""results/paper/comparison.csv (and its report table): our fits and measured numbers against
the paper's Tables I-IV and the numbers its text states."""
