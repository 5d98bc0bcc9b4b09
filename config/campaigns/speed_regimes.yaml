# Varying speed as operating regime (docs/CAMPAIGNS.md, "Regimes"): each
# speed held, run up and coasted down by 15 % over the job's 4 s, healthy
# and with the default inner-ring defect, at realism lab.
#   rotor-rig campaign config/campaigns/speed_regimes.yaml --out ds/speed_regimes
preset: defect
duration: 4.0
matrix:
  speed: [600.0, 700.0]
  speed_change: [0.0, 0.15, -0.15]
  defect.present: [true, false]
  realism: [lab]
