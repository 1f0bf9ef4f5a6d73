# Air on, NOT compensated (issue #11 §4): the simulated ball flies through air, the planner
# assumes vacuum (what the drag costs a planner that ignores it).
#   bbq batch --cases config/cases/paper_table1.csv --out DIR --jobs 1 --config config/scenarios/air_uncompensated.yaml
air:
  enabled: true
planner:
  drag_compensation: false
