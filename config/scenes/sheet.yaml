# The paper's reference sheet task (docs/REFERENCES.md): a thin plastic sheet lying flat. The
# suckers reach it 2 s after the vacuum is switched on (vacuum at t = 2 s, seal at t = 4 s).
name: sheet
description: thin smooth plastic sheet, flat, light
object:
  surface: smooth
  weight_n: 0.05
  contact_delay_s: 2.0
  seal_duration_s: 0.02
