# Unitree Go2's own choices, loaded over config/default.yaml (system/config.h LoadConfigOrDefault);
# what is not here is the shared default (chosen on Aliengo). Measured in MuJoCo with
# `bbq --robot go2` (the README's "Robots" has the figures):
# - Joint PD gains of the stand, the landing's damping and the squat at half of Aliengo's. Go2 is
#   16.1 kg against 24.9 with legs of 0.426 m against 0.5, so the same gains close a faster loop:
#   at 16 ms latency the stand oscillated and walked the crouched robot 1.4 m backwards before
#   the release (every plan refused), and at 12 ms 8 of 18 landings fell (sweep of 54 episodes:
#   ball (0.45, 1.45) / (0.3, 1.8) / (0.1, 1.6) m, targets 1.0-2.0 m, 8 / 12 / 16 ms). At half:
#   the crouch holds at 16 and 20 ms, 1 of 18 fell at 12 ms, none at 8 ms.
# - The flight's freeze keeps Aliengo's gains: at half, Table I at 8 ms landed 4.4-7.3 cm off
#   (2.2-4.4 cm with them).
control:
  stand:
    kp: [20, 50, 50]                        # N m/rad, [0, 1000]
    kd: [0.75, 1.25, 1.25]                  # N m s/rad, [0, 100]
  land:
    damp_kp: [15, 15, 15]                   # N m/rad, [0, 1000]
    damp_kd: [1.5, 2, 2]                    # N m s/rad, [0, 100]
    squat_kp: [20, 50, 50]                  # N m/rad, [0, 1000]
    squat_kd: [0.75, 1.25, 1.25]            # N m s/rad, [0, 100]
