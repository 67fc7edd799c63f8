<!--
  The seed's 4-DOF two-axle road vehicle (Ferenczi 1975, section 5, Fig. 1), pitch plane,
  written from its geometry at the default parameters of harness/model/vehicles/half_car.toml.

  Frame: x points to the FRONT of the vehicle, z up, y to the left; the body's pitch hinge turns
  about +y, so a positive pitch lowers the front and raises the rear. The body's centre of mass
  is at x = 0; the front axle, its suspension attachment and the road under it are at x = +b1
  (b1 = 1.2 m), the rear ones at x = -b2 (b2 = 1.5 m). Every spring-damper is a vertical spatial
  tendon between two sites at its physical attachment points, the body sites at the height of
  the centre of mass (so that pitching moves them only vertically to first order).

  Heights: road surface z = 0, hubs z = 0.3 m (tyre tendons 0.3 m long), body centre of mass
  z = 0.9 m (suspension tendons 0.6 m long). Gravity is on; each tendon's springlength is its
  reference length plus its static force divided by its stiffness, so the reference pose is the
  static equilibrium (the harness recomputes the preloads for other parameter values).

  The road under each tyre is a very heavy body (1e8 kg, weight compensated) on its own vertical
  slide joint; the harness writes its position and velocity every step, and drives it through
  an integrator actuator (force = road mass * act, act' = ctrl) with its prescribed
  acceleration, which keeps it on its trajectory inside the integrator's sub-stages. Left alone in a viewer,
  the tyre preloads accelerate it downwards by about 4e-5 m/s^2, which is not visible.

  Inertias: the axles are point masses on slide joints (their rotational inertia does nothing);
  the body's roll and yaw inertias do nothing either and are set equal to the pitch inertia J so
  that diaginertia satisfies the triangle inequality.

  Names are the harness's handles (harness/engines/mujoco/anchor.py sets parameters through
  MjSpec by these names): bodies front_axle, rear_axle, body, road_front, road_rear; joints
  front_axle_z, rear_axle_z, body_z, body_pitch, road_front_z, road_rear_z; sites road_*, hub_*,
  body_*; tendons tyre_front, tyre_rear, suspension_front, suspension_rear.

  Open it on its own:  python -m mujoco.viewer --mjcf=mjcf/half_car.xml
  This file is the independent anchor: the harness builds every vehicle, the half car included,
  from its description (harness/engines/mujoco/parts.py; exported to mjcf/generated/), and the
  tests check that the generated half car equals this one.
-->
<mujoco model="half_car">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="0.001" integrator="RK4" gravity="0 0 -9.81"/>
  <statistic center="0 0 0.4" extent="3.5"/>

  <default>
    <geom contype="0" conaffinity="0"/>
    <site size="0.03" rgba="0.9 0.9 0.1 1"/>
    <tendon width="0.03"/>
  </default>

  <visual>
    <global azimuth="90" elevation="-10"/>
  </visual>

  <worldbody>
    <light pos="0 -3 4" dir="0 1 -1"/>
    <geom name="ground" type="plane" size="4 1.5 0.01" pos="0 0 -0.12" rgba="0.4 0.45 0.4 1"/>

    <!-- the road under each tyre: prescribed by the harness -->
    <body name="road_front" pos="1.2 0 0" gravcomp="1">
      <joint name="road_front_z" type="slide" axis="0 0 1"/>
      <inertial pos="0 0 0" mass="1e8" diaginertia="1e8 1e8 1e8"/>
      <geom name="road_front" type="box" size="0.4 0.25 0.05" pos="0 0 -0.05" rgba="0.3 0.3 0.3 1"/>
      <site name="road_front" pos="0 0 0"/>
    </body>
    <body name="road_rear" pos="-1.5 0 0" gravcomp="1">
      <joint name="road_rear_z" type="slide" axis="0 0 1"/>
      <inertial pos="0 0 0" mass="1e8" diaginertia="1e8 1e8 1e8"/>
      <geom name="road_rear" type="box" size="0.4 0.25 0.05" pos="0 0 -0.05" rgba="0.3 0.3 0.3 1"/>
      <site name="road_rear" pos="0 0 0"/>
    </body>

    <!-- the running gear: point masses moving vertically -->
    <body name="front_axle" pos="1.2 0 0.3">
      <joint name="front_axle_z" type="slide" axis="0 0 1"/>
      <inertial pos="0 0 0" mass="40" diaginertia="1 1 1"/>
      <geom name="front_wheel" type="cylinder" size="0.3 0.1" zaxis="0 1 0" rgba="0.1 0.1 0.1 0.4"/>
      <site name="hub_front" pos="0 0 0"/>
    </body>
    <body name="rear_axle" pos="-1.5 0 0.3">
      <joint name="rear_axle_z" type="slide" axis="0 0 1"/>
      <inertial pos="0 0 0" mass="45" diaginertia="1 1 1"/>
      <geom name="rear_wheel" type="cylinder" size="0.3 0.1" zaxis="0 1 0" rgba="0.1 0.1 0.1 0.4"/>
      <site name="hub_rear" pos="0 0 0"/>
    </body>

    <!-- the body: heave slide and pitch hinge through its centre of mass -->
    <body name="body" pos="0 0 0.9">
      <joint name="body_z" type="slide" axis="0 0 1"/>
      <joint name="body_pitch" type="hinge" axis="0 1 0" pos="0 0 0"/>
      <inertial pos="0 0 0" mass="650" diaginertia="1100 1100 1100"/>
      <geom name="body_shell" type="box" size="1.8 0.4 0.12" pos="-0.15 0 0" rgba="0.2 0.4 0.8 0.5"/>
      <site name="body_com" pos="0 0 0" rgba="1 0.2 0.2 1"/>
      <site name="body_front" pos="1.2 0 0"/>
      <site name="body_rear" pos="-1.5 0 0"/>
    </body>
  </worldbody>

  <tendon>
    <!-- springlength = reference length + static force / stiffness (compressed springs) -->
    <spatial name="tyre_front" stiffness="200000" damping="150" springlength="0.3196745"
             rgba="0.9 0.5 0.1 1">
      <site site="road_front"/>
      <site site="hub_front"/>
    </spatial>
    <spatial name="tyre_rear" stiffness="200000" damping="150" springlength="0.31637725"
             rgba="0.9 0.5 0.1 1">
      <site site="road_rear"/>
      <site site="hub_rear"/>
    </spatial>
    <spatial name="suspension_front" stiffness="22000" damping="1800" springlength="0.761022727273"
             rgba="0.1 0.8 0.3 1">
      <site site="hub_front"/>
      <site site="body_front"/>
    </spatial>
    <spatial name="suspension_rear" stiffness="25000" damping="2000" springlength="0.71336"
             rgba="0.1 0.8 0.3 1">
      <site site="hub_rear"/>
      <site site="body_rear"/>
    </spatial>
  </tendon>

  <!-- Road drives: force = gain * act, act' = ctrl, gain = the road mass. The harness writes act
       (the road acceleration at the start of a step [m/s^2]) and ctrl (its rate [m/s^3]) so
       that the road joints follow u'' at the integrator's sub-stage times; idle here. -->
  <actuator>
    <general name="road_front_drive" joint="road_front_z" dyntype="integrator" gainprm="1e8"
             ctrllimited="false" actlimited="false"/>
    <general name="road_rear_drive" joint="road_rear_z" dyntype="integrator" gainprm="1e8"
             ctrllimited="false" actlimited="false"/>
  </actuator>
</mujoco>
