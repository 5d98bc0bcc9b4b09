# Run to failure as a dataset (docs/CAMPAIGNS.md, "Regimes"): the life of
# scenario run_to_failure as 40 jobs of 0.5 s each, one bag per snapshot,
# as the IMS (1 s every 10 min) and FEMTO/PRONOSTIA (0.1 s every 10 s) sets
# were made; labels.yaml of each carries its life, the onset and the
# remaining useful life and the surfaces' roughness.
#   rotor-rig campaign config/campaigns/run_to_failure.yaml --out ds/run_to_failure
preset: defect
duration: 0.5
degradation:
  life_h: 200.0
  snapshots: 40
  onset: 0.55
  acceleration: 0.8
  length: [0.3e-3, 4.0e-3]
  depth: [5.0e-6, 60.0e-6]
  roughness: 10.0
  scatter: 0.15
  seed: 11
matrix:
  realism: [lab]
