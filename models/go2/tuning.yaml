# Unitree Go2's own choices, loaded over config/default.yaml (io/config.h LoadConfigOrDefault).
