# bbq default configuration. Every tunable, SI units; each line says its unit and allowed range
# (or the words allowed).
# A scenario file lists only what it changes; unknown keys are errors. See 'bbq config'.
# The robot (models/<name>/): its description, models/<name>/robot.yaml, is generated from its
# URDF (models/gen_robot.py) and loaded into this section, then the robot's own choices,
# models/<name>/tuning.yaml, over this file; a scenario file (or --robot) may name another robot.
# Every robot figure of the planner, the controllers and the simulation is derived from the
# description (README "Robots"); `bbq config` prints the loaded robot.
robot:
  name: "aliengo"                           # one of: aliengo, go2
ball:
  mass: 0.057                               # kg, [0.0001, 10]
  radius: 0.0335                            # m, [0.001, 1]
  # What the robot sees of the ball (sections sensors, sim/ball_sensor.h): perfect: the releaser
  # tells the robot the ball's release state and time (the paper's); mocap, camera: seeded
  # detections of the true ball with latency, in RobotState::ball (the controller never sees
  # the truth); camera_render: the camera rendered offscreen and the ball found in the image.
  sensor: "perfect"                         # one of: perfect, mocap, camera, camera_render
  # How the ball is let go (section releases, sim/ball_release.h): releaser (the paper's: held
  # still at the case's point, let go at sim.release_time), hand (a person drops it), toss
  # (thrown from in front, through the case's point).
  release: "releaser"                       # one of: releaser, hand, toss
collision:
  restitution: 0.789                        # -, [0, 1]
  tangential_keep: 1                        # -, [0, 1]
world:
  gravity: 9.81                             # m/s^2, [0, 100]
  friction: 0.6                             # -, [0.01, 5]
planner:
  knots: 20                                 # -, [5, 200]
  t_jump: 0.08                              # s, [0, 5]
  stance_min: 0.1                           # s, [0.01, 2]
  stance_max: 0.5                           # s, [0.01, 2]
  flight_min: 0.08                          # s, [0, 2]
  flight_max: 0.4                           # s, [0, 2]
  takeoff_vz_min: 1.2                       # m/s, [0, 10]
  takeoff_vz_max: 2                         # m/s, [0, 10]
  takeoff_vx_max: 1.5                       # m/s, [0, 10]
  takeoff_pitch_max: 0.25                   # rad, [0, 1.5]
  takeoff_pitch_rate_max: 0.1                 # rad/s, [0, 20]
  hit_pitch_max: 0.35                       # rad, [0, 1.5]
  hit_l_fraction: 0.68                      # -, [0, 1]
  leg_extension_min: 0.36                   # -, [0, 1]
  leg_extension_max: 0.8                    # -, [0, 1]
  leg_speed_fraction: 0.8                   # -, [0.05, 1]
  force_z_min: 0                            # N, [0, 10000]
  force_z_max: 500                          # N, [0, 10000]
  approach_speed_min: 0.3                   # m/s, [0, 10]
  # The lateral rule (README "Lateral offsets"): the planner is planar (the robot's sagittal
  # plane; it does not step sideways, its trunk moves: lateral_* below). The ball's centre at
  # the hit must be within trunk_width / 2 - lateral_margin (5.0 cm) of the trunk top's centre,
  # and the trunk roll at the hit that lands the ball at target_y (the jump MPC makes it) within
  # max_hit_roll; else the request is infeasible, refused before the jump with the reason.
  lateral_margin: 0.025                     # m, [0, 1]
  max_hit_roll: 0.1                         # rad, [0, 0.5]
  # The trunk's sideways motion (src/bbq/model/lateral_motion.h): in the stance the feet push
  # sideways with a fixed share of the normal force and the CoM flies on, so that the trunk
  # top's centre is under the ball at the hit; within these limits (any 0: no motion, the reach
  # is the trunk top's alone).
  lateral_force_ratio_max: 0.3              # -, [0, 2]
  lateral_speed_max: 0.3                    # m/s, [0, 3]
  lateral_shift_max: 0.06                   # m, [0, 0.3]
  lateral_deadband: 0.03                    # m, [0, 0.3]
  # Keeping the ball clear of the landed robot (README "Keeping the ball clear of the robot"):
  # the rest x predicted from the take-off, x_t + vx (2 vz / g + landing_slide_time)
  # + landing_slide_gain vx |vx| (fitted on 40 closed-loop grid episodes at 8 ms).
  keep_clear: true
  clearance_margin: 0.045                   # m, [0, 1]
  landing_slide_time: 0.089                 # s, [0, 2]
  landing_slide_gain: 0.051                 # s^2/m, [0, 2]
  cost_scale: 0.0001                        # -, [1e-12, 1000]
  max_iterations: 200                       # -, [1, 100000]
  max_cpu_s: 0.5                            # s, [0.001, 600]
  tolerance: 1e-08                          # -, [1e-14, 0.01]
  constraint_tolerance: 1e-06               # -, [1e-14, 1]
  landing_tolerance: 0.001                  # m, [1e-09, 1]
  retries: 2                                # -, [0, 10]
  solver: "fast"                            # one of: fast, ipopt
  fast_mu_init: 1                           # -, [1e-12, 1000]
  fast_warm_mu_init: 1e-06                  # -, [1e-12, 1000]
  fast_bound_push: 0.001                    # -, [1e-12, 0.5]
  fast_warm_bound_push: 1e-06               # -, [1e-12, 0.5]
  fast_acceptable_tol: 1e-06                # -, [1e-14, 0.01]
  # With air (section air): the NLP's ball stays ballistic and an outer correction makes the
  # plan right for the drag flight (src/bbq/plan/planner.h): the NLP's ball becomes a virtual
  # ballistic release on the drag flight at the hit, its target moves by the drag landing's
  # miss, and it re-plans warm until the drag flight lands within drag_tolerance, at most
  # drag_iterations re-plans, all inside max_cpu_s. false: plan as in vacuum whatever the air
  # (the "not compensated" case); air off: none of it runs.
  drag_compensation: true
  drag_tolerance: 0.005                     # m, [1e-06, 1]
  drag_iterations: 6                        # -, [1, 50]
control:
  stand:
    stand_fraction: 0.7                     # -, [0.2, 0.95]
    crouch_fraction: 0.5                    # -, [0.2, 0.95]
    rise_time: 1                            # s, [0.01, 10]
    hold_time: 0.3                          # s, [0, 10]
    lower_time: 0.8                         # s, [0.01, 10]
    gravity_ramp_time: 0                    # s, [0, 10]
    level_feedback: true
    level_filter: 0.2                       # s, [0, 10]
    kp: [40, 100, 100]                      # N m/rad, [0, 1000]
    kd: [1.5, 2.5, 2.5]                     # N m s/rad, [0, 100]
  jump_mpc:
    horizon: 10                             # knots, [1, 16]
    dt_min: 0.01                            # s, [0.0001, 0.1]
    friction: 0.6                           # -, [0.01, 5]
    force_max: 250                          # N, [1, 5000]
    q_angle: [20, 20, 5]                    # 1/rad^2, [0, 1000000]
    # Added to the roll weight per metre the stance moves the CoM sideways (the plan's lateral
    # motion: the abducting legs turn the trunk; src/bbq/control/jump_mpc_params.h).
    lateral_roll_weight: 4000               # 1/(rad^2 m), [0, 1e+08]
    q_position: [50, 50, 100]               # 1/m^2, [0, 1000000]
    q_angular_velocity: [1, 1, 1]           # s^2/rad^2, [0, 1000000]
    q_velocity: [5, 5, 10]                  # s^2/m^2, [0, 1000000]
    terminal_scale: 5                       # -, [1, 1000]
    landing_weight: 10000                   # 1/m^2, [0, 1e+09]
    force_weight: 1e-06                     # 1/N^2, [1e-12, 1]
    com_offset: [0, 0, 0]                   # m, [-0.5, 0.5]
    rotor_feedforward: true
    link_feedforward: true
    joint_damping: 0.1                      # N m s/rad, [0, 10]
    joint_friction: 0.1                     # N m, [0, 10]
    joint_friction_speed: 0.05              # rad/s, [0.0001, 10]
    warm_start: true
    period: 0                               # s, [0, 0.1]
  flight:
    impedance_delay: 0.03                   # s, [0, 2]
    freeze_kp: [60, 60, 60]                 # N m/rad, [0, 1000]
    freeze_kd: [2, 2, 2]                    # N m s/rad, [0, 100]
    impedance_kp: [500, 500, 500]           # N/m, [0, 20000]
    impedance_kd: [15, 15, 15]              # N s/m, [0, 2000]
    swing_time: 0.1                         # s, [0, 2]
    swing_follows_roll: false
    # Attitude servo until the hit (control/flight.h): every hip (roll) and thigh (pitch) turns
    # by the integrated attitude error, the trunk turns back (angular momentum is conserved in
    # flight). [roll, pitch]; a gain of 0: that axis off.
    attitude_servo_gain: [30, 100]          # 1/s, [0, 1000]
    attitude_servo_lag: 0.02                # s, [0, 0.5]
    attitude_servo_max: [0.05, 0.15]        # rad, [0, 0.5]
  land:
    damp_time: 0.15                         # s, [0, 5]
    damp_kp: [30, 30, 30]                   # N m/rad, [0, 1000]
    damp_kd: [3, 4, 4]                      # N m s/rad, [0, 100]
    damp_gravity_compensation: true
    squat_time: 0.5                         # s, [0.01, 10]
    rest_fraction: 0.5                      # -, [0.2, 0.95]
    squat_kp: [40, 100, 100]                # N m/rad, [0, 1000]
    squat_kd: [1.5, 2.5, 2.5]               # N m s/rad, [0, 100]
    squat_level_feedback: false
    squat_mpc: true
    squat_mpc_period: 0.01                  # s, [0, 0.1]
  phases:
    # When a plan acts: "modelled" charges its work (solver runs and iterations) at the costs
    # below, so an episode is the same on every machine; "measured" its thread CPU time here.
    planning_latency: "modelled"            # one of: modelled, measured, fixed
    planning_budget: 0.08                   # s, [0, 5]
    planning_latency_fixed: 0.08            # s, [0, 5]
    # The planner's costs on the 2-core reference machine; `bbq bench planner` fits its own.
    cost_per_fast_solve_ms: 0.05            # ms, [0, 1000]
    cost_per_ipopt_solve_ms: 1.7            # ms, [0, 1000]
    cost_per_fast_iteration_ms: 0.1         # ms, [0, 1000]
    cost_per_ipopt_iteration_ms: 0.73       # ms, [0, 1000]
    takeoff_window: 0.03                    # s, [0, 1]
    min_flight_time: 0.05                   # s, [0, 2]
    command_latency: -1                     # s, [-1, 0.1]
  replan:
    enabled: true
    period: 0                               # s, [0, 1]
    budget: 0.003                           # s, [0, 1]
    min_stance_left: 0.03                   # s, [0, 1]
    # A failed warm re-plan also tries the cold attempts (true) or keeps the last good plan.
    cold_fallback: false
    # A re-plan's iteration budget over its solves (0: none); spent, the last good plan stays.
    max_iterations: 10                      # -, [0, 100000]
sim:
  scene: ""                                 # empty: models/<robot.name>/scene.xml
  timestep: 0.0005                          # s, [1e-05, 0.01]
  control_dt: 0.001                         # s, [0.0001, 0.05]
  latency_ms: 0                             # ms, [0, 20]
  seed: 1                                   # -, [0, 1000000000]
  duration: 8                               # s, [0.01, 600]
  noise_joint_pos: 0.0005                   # rad, [0, 0.1]
  noise_joint_vel: 0.02                     # rad/s, [0, 10]
  noise_base_pos: 0.001                     # m, [0, 0.1]
  noise_base_rot: 0.002                     # rad, [0, 0.1]
  noise_base_vel: 0.01                      # m/s, [0, 1]
  noise_gyro: 0.005                         # rad/s, [0, 1]
  foot_contact_force: 5                     # N, [0, 1000]
  joint_damping: 0.1                        # N m s/rad, [0, 10]
  joint_friction: 0.1                       # N m, [0, 10]
  joint_friction_speed: 0.05                # rad/s, [0.0001, 10]
  motor_speed_limit: true
  motor_knee_fraction: 0.6                  # -, [0, 0.99]
  impratio: 10                              # -, [1, 100]
  noslip_iterations: 2                      # -, [0, 100]
  foot_solref: [0.005, 1]                   # s, -, [0, 1]
  ball_trunk_solref: [0.03, 0.075]          # s, -, [0, 1]
  ball_trunk_solimp: [0.99, 0.99, 0.001]    # -, -, m, [0, 1]
  ball_floor_solref: [0.02, 0.1]            # s, -, [0, 1]
  ball_floor_solimp: [0.99, 0.99, 0.001]    # -, -, m, [0, 1]
  init_joints: [0, 0.8, -1.6]               # rad, [-3.5, 3.5]
  init_clearance: 0                         # m, [0, 1]
  start: "stand_up"                         # one of: stand_up, saved
  release_time: 2.5                         # s, [0, 600]
  settle_speed: 0.05                        # m/s, [0, 10]
  upright_tilt_max: 0.3                     # rad, [0, 3.2]
  success_radius: 0.1                       # m, [0, 10]
  video_fps: 30                             # Hz, [1, 240]
  video_width: 640                          # px, [16, 3840]
  video_height: 360                         # px, [16, 2160]
  strip_frames: 6                           # -, [1, 20]
# Randomised episodes (issue #12 §1; src/bbq/sim/randomize.h). Off by default: every episode then
# runs the nominal model and every figure is as without this section. On, each episode draws its
# truth from these ranges and its seed (sim.seed, or the case's seed): uniform on each [lo, hi],
# one hashed stream per factor, so the same seed gives the same truth whatever else runs. The
# truth goes to the simulated robot and ball only; every controller and the planner keep the
# nominal robot, ball, collision and world sections, the nominal sim noise and the nominal
# sim.latency_ms (the latency the loop was designed for: a controller cannot measure its own
# latency, and compensating the true one would hide the mismatch), and their centroidal
# measurement is computed with the nominal masses. Each episode's values are in its summary's
# `randomized` object and in results.csv as rand_<name>, so `bbq sim --from-result` re-runs it.
randomize:
  enabled: false
  # Every robot body's mass and its rotational inertia (MuJoCo body_mass, body_inertia) times
  # this: the total mass scales by it, the mass distribution does not change.
  mass_scale: [0.9, 1.1]                    # -, [0.5, 2]
  # Added to the trunk's centre of mass along trunk x (body_ipos of the trunk).
  trunk_com_dx_m: [-0.02, 0.02]             # m, [-0.1, 0.1]
  # Every robot body's rotational inertia about its own CoM (body_inertia) times this, on top of
  # mass_scale. The whole robot's inertia (robot.inertia_*) changes less, its parallel-axis part
  # being unchanged: x 1.2 here makes the crouched robot's pitch inertia x 1.058.
  inertia_scale: [0.8, 1.2]                 # -, [0.5, 2]
  # Torque delivered per commanded torque (actuator_gear): the torque limits and the torque-speed
  # curve scale with it (the log's tau_* columns are the delivered torques).
  motor_strength_scale: [0.85, 1.1]         # -, [0.5, 1.5]
  # sim.joint_damping (dof_damping) times this, every joint.
  joint_damping_scale: [0.5, 2]             # -, [0, 10]
  # sim.joint_friction times this: the amplitude of the harness's smoothed Coulomb friction
  # torque (MuJoCo's dof_frictionloss stays 0, sim_params.h says why), every joint.
  joint_friction_scale: [0.5, 2]            # -, [0, 10]
  # Foot-floor friction coefficient (geom_friction of the four feet and of the floor; other
  # robot geoms keep world.friction, so they touch the floor with max(world.friction, this)).
  foot_friction: [0.4, 1.2]                 # -, [0.01, 5]
  # True loop latency, replacing sim.latency_ms in the command queue.
  latency_ms: [0, 16]                       # ms, [0, 20]
  # Per-tick jitter: each tick's command acts latency_ms + u * latency_jitter_ms after its
  # measurement, u uniform in [0, 1) drawn afresh every tick from the episode's seed (rounded up
  # to a physics step; a command never acts before the one of the tick before it). Not sampled:
  # recorded with the episode's values so that a re-run draws the same jitter.
  latency_jitter_ms: 1                      # ms, [0, 20]
  # sim.noise_joint_pos and sim.noise_joint_vel times this.
  joint_noise_scale: [0.5, 2]               # -, [0, 10]
  # sim.noise_base_rot, sim.noise_gyro (the IMU) and sim.noise_base_pos, sim.noise_base_vel
  # (the state estimate built on it) times this.
  imu_noise_scale: [0.5, 2]                 # -, [0, 10]
  # Ball-trunk normal restitution e: sets the damping ratio z of the ball_trunk pair's solref,
  # e = exp(-pi z / sqrt(1 - z^2)) (the law sim.ball_trunk_solref was calibrated with; MuJoCo's
  # bounces at the 0.5 ms step average up to 0.012 above it, tests/sim/randomize_test.cc).
  ball_restitution: [0.75, 0.85]            # -, [0.3, 0.95]
  # Ball mass and radius (body_mass, geom_size; thin-shell inertia 2/3 m r^2).
  ball_mass_kg: [0.056, 0.0594]             # kg, [0.001, 1]
  ball_radius_m: [0.0327, 0.0343]           # m, [0.01, 0.1]
  # Release-state noise of the ball sensor: the true release position and velocity are the told
  # ones plus zero-mean Gaussian offsets with these standard deviations on x, y and z (0: the
  # perfect releaser of today; the controllers are told the request).
  release_position_sigma_m: 0               # m, [0, 0.1]
  release_velocity_sigma_mps: 0             # m/s, [0, 1]
sensors:
  # The ball sensors of ball.sensor (sim/sensor_params.h states the models). Frames are due every
  # 1 / rate_hz s on the simulated clock and captured at the first 0.5 ms physics step at or after
  # that (the true state then), delivered latency later in the first control tick t with arrival
  # in (t - control_dt, t]. Every draw is seeded by (sim.seed, the sensor, the frame): the
  # robot's own sensor noise is as with ball.sensor = perfect.
  mocap:
    # External motion capture: the ball centre + N(0, sigma^2) per axis of W; a frame not
    # already lost starts a dropout with probability `dropout`, of dropout_run frames on average
    # (2.9 % of the frames lost with these values).
    rate_hz: 200                            # Hz, [1, 2000]
    latency_ms: 5                           # ms, [0, 500]
    sigma: 0.001                            # m, [0, 0.1]
    dropout: 0.01                           # -, [0, 0.5]
    dropout_run: 3                          # frames, [1, 100]
  camera:
    # A depth camera on the trunk (D435-like), its frame C OpenCV's (z optical axis, x right, y
    # down): at pos_B in the trunk frame, looking straight up (image x along the trunk's -y)
    # tilted forward by pitch; its pose from the TRUE trunk pose at the capture. No detection
    # outside the field of view, nearer than min_range (depth) or behind a robot body (mj_ray
    # from the optical centre to the ball centre); else missed with miss_rate, an outlier
    # (uniform within outlier_range of the ball) with outlier_rate, else the true centre +
    # N(0, sigma^2) per axis of C: lateral pixel_sigma Z / f (f = 320 px / tan(hfov / 2): 1.48 mm
    # per axis at 1 m, 2.1 mm over both), depth depth_sigma_1m Z^2 (stereo: sigma_Z = Z^2
    # sigma_d / (f b), Intel RealSense D400 datasheet's RMS model). Each detection carries
    # that covariance in W. The pose sees a ball falling from the paper's box over 81-88 % of
    # its fall to the hit (0.28 m, 0.35 rad saw none at x = 0).
    pos_B: [0.1, 0, 0.06]                   # m, [-2, 2]
    pitch: 0.15                             # rad, [-1.6, 1.6]
    hfov_deg: 87                            # deg, [1, 170]
    vfov_deg: 58                            # deg, [1, 170]
    # The image of camera_render (the model states pixel_sigma at 640 px).
    width: 160                              # px, [16, 4096]
    height: 106                             # px, [16, 4096]
    rate_hz: 60                             # Hz, [1, 1000]
    latency_ms: 30                          # ms, [0, 500]
    pixel_sigma: 0.5                        # px, [0, 20]
    depth_sigma_1m: 0.004                   # m, [0, 0.5]
    min_range: 0.1                          # m, [0, 10]
    miss_rate: 0.05                         # -, [0, 1]
    outlier_rate: 0.01                      # -, [0, 1]
    outlier_range: 0.5                      # m, [0, 10]
releases:
  # The releases of ball.release (sim/release_params.h states the models), drawn from the
  # episode's sim.seed (their own streams): a case row and a seed fix the episode. The summary's
  # release_truth is the true release (t, p, v in W); release_time is the one a perfect sensor
  # tells the robot (the hand's release, the moment a toss passes the case point).
  hand:
    # A person drops the ball: at the case's point + an offset uniform in +-offset_box (x, y,
    # z), at a time uniform in time_window (after the crouch), with velocity = the hand's + N(0,
    # velocity_sigma^2) per axis. Before, the ball is held on the hand's smooth path: into place
    # from approach_offset away (over approach_duration, ending hold_before before the release)
    # and a sway of sway_amplitude per axis at sway_hz (random phases) all along.
    offset_box: [0.03, 0.02, 0.03]          # m, [0, 0.5]
    time_window: [2.3, 3]                   # s, [0, 600]
    velocity_sigma: 0.15                    # m/s, [0, 2]
    approach_offset: [-0.1, 0.05, -0.25]    # m, [-2, 2]
    approach_duration: 0.8                  # s, [0.01, 10]
    hold_before: 0.4                        # s, [0, 10]
    sway_amplitude: 0.02                    # m, [0, 0.2]
    sway_hz: 1                              # Hz, [0, 10]
  toss:
    # Thrown from in front in a lob that comes down through the case's point (+ a lateral offset
    # in +-case_y) with horizontal speed `speed` from heading_deg (0: from +x; + from +y), its
    # apex apex_above over the point, thrown from throw_z height (the throw point follows: 0.1-1
    # m in front of the point with these values), reaching the point at a time in
    # arrival_window. The ranges are what the planner solves at the case point (|vx| <= ~1.5
    # m/s, a descent of <= 3 m/s); a throw from 1-3 m away through the paper's box needs 3 m/s
    # across or a 5 m/s descent there, which it does not. The throw is solved for the flight
    # model (air.enabled: with drag). No sensor sees the ball before the throw.
    speed: [0.2, 1]                         # m/s, [0, 10]
    heading_deg: [-20, 20]                  # deg, [-90, 90]
    apex_above: [0.1, 0.4]                  # m, [0, 30]
    throw_z: [1, 1.5]                       # m, [0.1, 5]
    case_y: 0.02                            # m, [0, 0.5]
    arrival_window: [3.6, 4.1]              # s, [0, 600]
# Air (issue #11 §4; src/bbq/model/ball_flight.h). Off: vacuum, the paper's model, and the
# simulation's MuJoCo model is exactly as without this section. On: the simulation sets MuJoCo's
# opt.density and opt.viscosity and gives the ball MuJoCo 2.2.2's ellipsoid fluid model with the
# blunt-drag coefficient drag_coefficient / 2 (for a sphere that is the quadratic drag
# F = -1/2 rho C_d pi r^2 |v| v, plus MuJoCo's Stokes term 6 pi mu r v; the derivation is in
# src/bbq/sim/simulation.cc, ApplyAir); the robot's bodies get no drag, lift or added mass. The
# planner (planner.drag_compensation) and the ball estimator predict the ball with the same
# quadratic drag, k = rho C_d pi r^2 / (2 m) (ball.mass, ball.radius).
air:
  enabled: false
  # Dry air at 20 C and sea level: its density and dynamic viscosity.
  density: 1.204                            # kg/m^3, [0, 10]
  viscosity: 1.81e-05                       # Pa s, [0, 1]
  # A new tennis ball: 0.55 (Mehta & Pallis 2001, "Sports ball aerodynamics"); measured back
  # from the simulated motion in tests/sim/air_test.cc.
  drag_coefficient: 0.55                    # -, [0, 5]

# The ball estimator (src/bbq/estimate/ball_estimator.h: release detection, then an EKF on the
# ball's position and velocity with gravity and drag), used when ball.sensor is not `perfect`.
estimator:
  # Process noise: white acceleration of PSD accel_noise^2 per axis, for what the drag model
  # leaves out (C_d, spin, wind). 0: the flight model is taken as exact.
  accel_noise: 0.05                         # m/s^1.5, [0, 100]
  # Outlier gate on the innovation's squared Mahalanobis distance (chi^2, 3 dof: 11.34 loses
  # 1 % of good detections, 16.27 loses 0.1 %).
  gate_chi2: 16.27                          # -, [1, 1000]
  # Latency compensation: detections captured up to this long before the newest are kept, so a
  # late one is inserted at its capture time and the filter re-run; older ones are dropped.
  history: 0.3                              # s, [0, 10]
  # Release detection: the detections of the last detect_window are fitted, for each tau on a
  # release_time_step grid (pre_window of held detections before tau in), under two hypotheses
  # that share the hand's path before tau (a cubic: acceleration of prior held_accel_sigma, jerk
  # of prior held_jerk_sigma): held all through (after tau a quadratic whose acceleration is
  # never below -held_accel_max vertically, a velocity jump of prior held_dv_sigma only: the
  # cubic's own error) and free fall from tau (the known gravity + drag, a velocity jump of
  # prior release_dv_sigma). The release is declared once min_free_samples follow tau, the free
  # fit passes its chi^2 test at fit_chi2_p and chi^2(held) - chi^2(free) >= detect_glr.
  detect_window: 0.4                        # s, [0.02, 10]
  pre_window: 0.3                           # s, [0, 10]
  min_free_samples: 5                       # -, [2, 1000]
  held_accel_max: 3                         # m/s^2, [0, 9]
  held_accel_sigma: 3                       # m/s^2, [0.01, 100]
  # (a +-3 m/s^2 motion at 2 Hz has a jerk of 38 m/s^3)
  held_jerk_sigma: 50                       # m/s^3, [0.01, 10000]
  release_dv_sigma: 0.15                    # m/s, [0.0001, 100]
  held_dv_sigma: 0.03                       # m/s, [0.0001, 100]
  detect_glr: 25                            # -, [0, 1000000]
  # The release test must pass at detect_confirm consecutive detections (a false alarm of the
  # noise rarely repeats; it costs one detection of delay).
  detect_confirm: 1                         # -, [1, 100]
  fit_chi2_p: 0.999                         # -, [0.5, 0.999999]
  release_time_step: 0.001                  # s, [1e-05, 0.1]
  # The filter's prior at tau: the held detections' fit (position, velocity at tau), its
  # covariance inflated for the let-go's jump and an error of tau of this sigma; 0: a weak prior
  # (only the detections after tau count).
  release_time_sigma: 0.02                  # s, [0, 1]
  # The crossing prediction (the hit point) is trusted when the sigma of the crossing point in
  # the plane of the height (largest axis, timing error included) is at most this.
  trust_sigma: 0.01                         # m, [1e-05, 10]
  # Consecutive gated detections after which the free flight is taken as broken (the ball was
  # hit or caught): the filter stops and the detection starts again. 0: never.
  lose_after: 10                            # -, [0, 100000]
  # PredictCrossing looks at most this far ahead.
  max_horizon: 5                            # s, [0.01, 100]
