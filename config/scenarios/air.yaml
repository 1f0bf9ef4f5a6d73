# Air on, compensated (issue #11 §4): the simulated ball flies through air (MuJoCo's fluid
# model, section air of config/default.yaml) and the planner plans for the drag flight.
#   bbq batch --cases config/cases/paper_table1.csv --out DIR --jobs 1 --config config/scenarios/air.yaml
air:
  enabled: true
planner:
  drag_compensation: true
