<!-- bbq scene: the Aliengo (aliengo.xml), a flat floor and a free tennis ball.
     Loaded by src/bbq/sim (which overwrites timestep, friction, damping etc. from config) and
     viewable as is: `simulate models/scene.xml` (Debian package libmujoco-samples).
     Contact choices (DESIGN.md §6, calibrated by tests/sim/contact_calibration_test.cc):
     - elliptic friction cones with impratio 10: loaded feet do not creep inside the cone.
     - ball-trunk: explicit frictionless pair (condim 1), so the ball's tangential velocity
       relative to the trunk is kept (k_t = 1) and the normal restitution is set by solref/solimp
       alone; measured e goes into config/default.yaml (collision.restitution).
     - restitution depends on the timestep: calibrated at 0.5 ms, the shipped step. -->
<mujoco model="bbq_scene">
  <include file="aliengo.xml"/>
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.0005" cone="elliptic" impratio="10" noslip_iterations="2" gravity="0 0 -9.81"/>
  <size nconmax="200" njmax="600"/>
  <visual>
    <global offwidth="1280" offheight="720" azimuth="90" elevation="-15"/>
    <!-- No multisampling offscreen: bbq sim --video renders in software (OSMesa). -->
    <quality shadowsize="2048" offsamples="0"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.6 0.6 0.6" specular="0.1 0.1 0.1"/>
  </visual>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.32 0.36 0.40" rgb2="0.42 0.46 0.50"
             width="512" height="512"/>
    <material name="grid" texture="grid" texrepeat="8 8" reflectance="0.1"/>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.6 0.75 0.9" rgb2="1 1 1"
             width="256" height="256"/>
  </asset>
  <worldbody>
    <light name="sun" pos="0 -2 4" dir="0 0.4 -1" directional="true" castshadow="true"/>
    <!-- Floor: collides with robot geoms (contype 2); the ball uses the ball_floor pair. -->
    <geom name="floor" type="plane" size="0 0 0.05" material="grid" contype="1" conaffinity="2"
          condim="3" friction="0.6 0.005 0.0001"/>
    <!-- Target marker (moved by the harness; visual only). -->
    <site name="target" type="cylinder" size="0.05 0.001" pos="1 0 0" rgba="1 0.3 0.1 0.8"/>
    <!-- ITF tennis ball: 57 g, r = 33.5 mm, thin shell I = 2/3 m r^2. Collides with the legs by
         bitmask (contype/conaffinity 4); with trunk and floor only through the pairs below. -->
    <body name="ball" pos="0.3 0 1.8">
      <freejoint name="ball"/>
      <inertial pos="0 0 0" mass="0.057" diaginertia="4.2646e-5 4.2646e-5 4.2646e-5"/>
      <geom name="ball" type="sphere" size="0.0335" contype="4" conaffinity="4" condim="3"
            rgba="0.85 0.95 0.2 1"/>
    </body>
  </worldbody>
  <contact>
    <!-- solref (timeconst s, dampratio -), solimp (dmin, dmax, width m): see the calibration
         test. Values here are overwritten from config (sim.ball_trunk_solref ...). -->
    <pair name="ball_trunk" geom1="ball" geom2="trunk" condim="1" solref="0.03 0.075"
          solimp="0.99 0.99 0.001"/>
    <pair name="ball_floor" geom1="ball" geom2="floor" condim="3" friction="0.6 0.6 0.005 0.0001 0.0001"
          solref="0.02 0.1" solimp="0.99 0.99 0.001"/>
  </contact>
</mujoco>
