# The sheet, knocked 5 s after the seal (in transport, for the default timings) by a load
# larger than the suckers can hold: the object slips off and the vacuum falls back.
name: slip
description: sheet that slips off in transit
object:
  surface: smooth
  weight_n: 0.05
  contact_delay_s: 1.0
  seal_duration_s: 0.02
  disturbance:
    after_seal_s: 5.0
    load_n: 3.0
