# Linear mu(I) of Parez et al. (Fig. 3a), constant phi and h, no N1, no slip (the paper's Fig. 4).
# One template for every angle: python -m continuum run config/scenes/linear.yaml --set angle=24
angle: 24
e_n: 0.5
effects: {rheology: linear, n1: false, dilatancy: false, dilation: false, slip: none}
parameters: paper          # or a fitted file in the paper_values.yaml schema (--set parameters=PATH)
bed: {h_min: 25}           # layer height at rest (d); the paper used ~50
numerics:
  elements: 50
  rtol: 1.0e-4
  order: 5        # largest BDF order (variable order 1-5; continuum/NUMERICS.md)
  atol: 1.0e-6
  t_final: 20000
  report_times: [5, 10, 20, 50, 100, 200, 300, 500, 1000, 2000, 3000, 5000, 10000, 20000]
  regularisation: 1.0e-6   # delta in sign(gdot) -> gdot / sqrt(gdot^2 + delta^2)
  stop_at_steady: true
outputs: {profiles: true, progress: true}
