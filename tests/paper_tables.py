"""Tables I-IV of the paper, typed in once for the tests (independently of the YAML copy)."""

JFP05 = dict(mu_s=0.23, mu_m=0.69, I0=0.20)
MK05 = dict(mu_s=0.24, c1=0.68, c2=0.22, I0=0.39)
MK01 = dict(mu_s=0.26, c1=0.92, c2=0.36, I0=0.69)
DIL05 = dict(phi_max=0.82, a=0.31, alpha=1.00)
DIL01 = dict(phi_max=0.82, a=0.30, alpha=0.99)
N1_05 = dict(A=0.10, B=0.43, C=-0.1, K=-0.06)
N1_01 = dict(A=0.16, B=0.39, C=-0.1, K=-0.06)
