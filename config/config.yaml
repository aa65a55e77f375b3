# Default (laptop) scenes: `snakemake --cores 2` regenerates every result below in minutes.
# The paper's full grid is config/paper.yaml. Every quantity is dimensionless
# (d, sqrt(d/g), sqrt(g d), rho_p g d).

# Continuum predictions (issue 2). Each run names a scene template in config/scenes/,
# the restitution coefficient whose parameter table it takes, and the angles in degrees.
continuum:
  parameters: paper            # 'paper' = continuum/data/paper_values.yaml
  runs:
    - {scene: mk_n1, e_n: 0.5, angles: [20, 24, 28, 32, 36, 40, 42]}
    - {scene: mk_n1, e_n: 0.1, angles: [20, 28, 36, 42]}
    - {scene: mk_const_h, e_n: 0.5, angles: [28, 36, 42]}
    - {scene: mk_no_n1, e_n: 0.5, angles: [28, 36]}
    - {scene: jfp, e_n: 0.5, angles: [20, 24, 28, 32]}
    - {scene: linear, e_n: 0.5, angles: [20, 24, 28]}
