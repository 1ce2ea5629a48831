# The rule-based expert on pharos-street-v1 (intersections preset: signals and two-way stops with cross
# vehicles): baselines/street_expert.py, which also waits for a cross gap at a stop sign.
#   python -m lab.cli train configs/rule_based_street_v1.yaml
base: rule_based_accel.yaml
name: rule_based_street_v1
env:
  id: pharos-street-v1
  config: {road: {preset: intersections}}
