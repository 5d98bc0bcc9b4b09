# Issue 14's evaluation campaign: 2 speeds × (inner, outer, roller, healthy),
# 3 s each (the reference detector reports once 2 s of samples are in).
#   rotor-rig evaluate config/diagnosis_campaign.yaml --detector "python examples/reference_detector.py" --out out/eval
# Jobs: 0-3 = 600 rad/s inner, outer, roller, none; 4-7 = 700 rad/s the same.
preset: defect
duration: 3.0
matrix:
  speed: [600.0, 700.0]
  fault: [inner, outer, roller, none]
