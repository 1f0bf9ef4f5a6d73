# Aliengo's own choices, loaded over config/default.yaml (system/config.h LoadConfigOrDefault).
# config/default.yaml's planner bounds, gains and contact settings were chosen on Aliengo, the
# paper's robot (DESIGN.md §6), so this robot changes none of them; a scenario file still can.
