# Ablation: the full model with a constant layer height h = h_min (no dilation, nothing remapped).
angle: 36
e_n: 0.5
effects: {rheology: mk, n1: true, n1_continuous: true, dilatancy: true, dilation: false, slip: none}
parameters: paper          # or a fitted file in the paper_values.yaml schema (--set parameters=PATH)
bed: {h_min: 25}           # layer height at rest (d); the paper used ~50
numerics:
  elements: 50
  rtol: 1.0e-4
  order: 5        # largest BDF order (variable order 1-5; continuum/NUMERICS.md)
  atol: 1.0e-6
  t_final: 20000
  report_times: [1, 2, 5, 10, 20, 30, 50, 75, 100, 150, 200, 250, 300, 400, 500, 600, 700, 800,
                 1000, 1250, 1500, 1750, 2000, 2500, 3000, 3500, 4000, 5000, 6000, 7000, 8000,
                 10000, 12500, 15000, 17500, 20000]   # dense: Figs. 13, 15 draw every one
  regularisation: 1.0e-6   # delta in sign(gdot) -> gdot / sqrt(gdot^2 + delta^2)
  stop_at_steady: true
outputs: {profiles: true, progress: true}
