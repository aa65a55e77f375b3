# JFP mu(I) (Eq. 8, Table I) with dilatancy and layer dilation, no N1 (the paper's Sec. IV B).
angle: 24
e_n: 0.5
effects: {rheology: jfp, n1: false, dilatancy: true, dilation: true, slip: none}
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
