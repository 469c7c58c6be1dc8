# Cassie: the one list of the robot's facts (the single source of truth).
#
# Every other copy is generated from this file or read from it at start-up:
#   - generated/robot/cassie_robot.rs    Rust constants for the core crate (mtc gen, codegen/mtc_codegen/robot.py)
#   - generated/robot/cassie_robot.json  the same, for the simulator (sim/) and the Python tools
#   - generated/model/cassie.xml         gears, torque limits, rotor inertias of the MuJoCo model
#   - codegen/mtc_codegen/gaitopt        joint ranges and the torque-speed envelope of the optimizer
# Change a number here, run `mtc gen`, and every side follows. Facts come from ../shared/DESIGN.md
# (section named in each comment); where a value is not in DESIGN.md, `source:` says where it is from.
#
# Conventions: protocol order of the motors within a leg is hip_roll, hip_yaw, hip_pitch, knee, toe
# (DESIGN.md "Robot link"); left leg first. Joint-side quantities unless a key says motor.
version: 1

legs: [left, right]

# DESIGN.md "Cassie facts" (gear, torque limit) and "Motors and sensors" (no-load speed, encoder bits).
# Speed-dependent torque limit: limit = clamp(2 tau_max (1 - |w_motor| / w_max), 0, tau_max),
# w_motor = gear * w_joint: full torque up to w_max / 2, zero at w_max.
motors:
  - {name: hip_roll,  gear: 25.0, torque_limit: 112.5, no_load_rpm: 2900.0, encoder_bits: 13, rotor_inertia: 61.0e-6}
  - {name: hip_yaw,   gear: 25.0, torque_limit: 112.5, no_load_rpm: 2900.0, encoder_bits: 13, rotor_inertia: 61.0e-6}
  - {name: hip_pitch, gear: 16.0, torque_limit: 195.2, no_load_rpm: 1300.0, encoder_bits: 13, rotor_inertia: 365.0e-6}
  - {name: knee,      gear: 16.0, torque_limit: 195.2, no_load_rpm: 1300.0, encoder_bits: 13, rotor_inertia: 365.0e-6}
  - {name: toe,       gear: 50.0, torque_limit: 45.0,  no_load_rpm: 5500.0, encoder_bits: 18, rotor_inertia: 4.9e-6}
# rotor_inertia (kg m^2, motor side): not in DESIGN.md; from memory of Agility's public simulator
# (cassie-mujoco-sim, rotor inertias of its MJCF), unverified (docs/model.md says so too).

# Torque delay of the motor model: 6 ticks of 0.5 ms (DESIGN.md "Motors and sensors").
torque_delay_ticks: 6
control_period_s: 0.0005

# Joint encoders of a leg block, in wire order (+150: position, velocity of each); DESIGN.md "Motors
# and sensors" (bits per joint revolution).
joint_encoders:
  - {name: shin,   bits: 18}
  - {name: tarsus, bits: 18}
  - {name: toe,    bits: 13}

# The leg's seven joints in control-model order (mtc::model COORDS: per leg 7 coordinates).
# wire = sign * model + offset, per leg [left, right] (DESIGN.md "Joint angles on the wire are the
# robot's"): the model (and the MuJoCo model) use the SDF's angles, the wire Agility's.
# range: the robot's joint range in the robot's (wire) convention, per leg [[lo, hi], [lo, hi]]
# (DESIGN.md; hip roll right mirrored). The tarsus range is not in DESIGN.md: it is the SDF's limits of
# *-shin-tarsus-joint, [-0.13963, 1.95477], converted (+1.0123).
# stand: the nominal standing pose in the robot's convention, per leg (DESIGN.md: the reference
# simulator's start). DESIGN.md lists hip roll 0.0045 "both legs"; the right leg's value is mirrored
# here (-0.0045), as hip roll's range is, so the pose is left-right symmetric (source: Agility's public
# simulator starts the right hip roll at -0.0045).
joints:
  - name: hip_roll
    sign: [1, 1]
    offset: [0.0, 0.0]
    range: [[-0.2618, 0.3927], [-0.3927, 0.2618]]
    stand: [0.0045, -0.0045]
  - name: hip_yaw
    sign: [-1, 1]
    offset: [0.0, 0.0]
    range: [[-0.3927, 0.3927], [-0.3927, 0.3927]]
    stand: [0.0, 0.0]
  - name: hip_pitch
    sign: [1, 1]
    offset: [0.0, 0.0]
    range: [[-0.8727, 1.3963], [-0.8727, 1.3963]]
    stand: [0.4973, 0.4973]
  - name: knee
    sign: [1, 1]
    offset: [-0.7853981633974483, -0.7853981633974483]
    range: [[-2.8623, -0.6458], [-2.8623, -0.6458]]
    stand: [-1.1997, -1.1997]
  - name: shin
    sign: [1, 1]
    offset: [0.0, 0.0]
    range: [[-0.349, 0.349], [-0.349, 0.349]]
    stand: [0.0, 0.0]
  - name: tarsus
    sign: [1, 1]
    offset: [1.0123, 1.0123]
    range: [[0.87267, 2.96707], [0.87267, 2.96707]]
    stand: [1.4267, 1.4267]
  - name: toe
    sign: [1, 1]
    offset: [0.0, 0.0]
    range: [[-2.4435, -0.5236], [-2.4435, -0.5236]]
    stand: [-1.5968, -1.5968]

# Nominal standing: pelvis height (m) in the reference simulator (feet flat about 4 mm above ground).
stand_pelvis_height: 1.01

# Springs (DESIGN.md "Cassie facts"), N m/rad.
springs: {knee: 1500.0, heel: 1250.0}

# IMU (DESIGN.md "Motors and sensors"): position in the pelvis frame (m), axes aligned with it; noise
# standard deviations and saturation of the VectorNav model.
imu:
  position: [0.03155, 0.0, -0.07996]
  gyro_noise_std: 5.0e-4
  accel_noise_std: 1.0e-2
  gyro_saturation: 34.9
  accel_saturation: 157.0

# The paper's nine virtual constraints (eq. h), in the order of mtc::model::outputs and the gait
# tables (DESIGN.md "The controller").
outputs: [torso_pitch, torso_roll, stance_hip_yaw, swing_hip_yaw, r_c, p_st_sw_x, p_st_sw_y, p_st_sw_z, swing_toe_pitch]

# The UDP link (DESIGN.md "Robot link"). Little-endian, unpadded, floats as f32. Each struct is a list
# of [name, offset, type, count]; count 0 = scalar; a type naming another struct nests it (count = an
# array of blocks). The generator checks that fields tile each struct exactly to its size.
protocol:
  robot_port: 25000
  controller_port: 25001
  header_len: 2
  radio_sto_channel: 8     # channel[8] < 1: safe torque off
  structs:
    drive:
      size: 30
      fields:
        - [status_word, 0, u16, 0]
        - [position, 2, f32, 0]
        - [velocity, 6, f32, 0]
        - [torque, 10, f32, 0]
        - [drive_temperature, 14, f32, 0]
        - [dc_link_voltage, 18, f32, 0]
        - [torque_limit, 22, f32, 0]
        - [gear_ratio, 26, f32, 0]
    leg:
      size: 178
      fields:
        - [drives, 0, drive, 5]
        - [shin_position, 150, f32, 0]
        - [shin_velocity, 154, f32, 0]
        - [tarsus_position, 158, f32, 0]
        - [tarsus_velocity, 162, f32, 0]
        - [foot_position, 166, f32, 0]
        - [foot_velocity, 170, f32, 0]
        - [medulla_counter, 174, u8, 0]
        - [medulla_cpu_load, 175, u16, 0]
        - [reed_switch_state, 177, u8, 0]
    battery:
      size: 73
      fields:
        - [data_good, 0, u8, 0]
        - [state_of_charge, 1, f32, 0]
        - [voltage, 5, f32, 12]
        - [current, 53, f32, 0]
        - [temperature, 57, f32, 4]
    radio:
      size: 66
      fields:
        - [receiver_signal_good, 0, u8, 0]
        - [medulla_signal_good, 1, u8, 0]
        - [channel, 2, f32, 16]
    vector_nav:
      size: 63
      fields:
        - [data_good, 0, u8, 0]
        - [vpe_status, 1, u16, 0]
        - [pressure, 3, f32, 0]
        - [temperature, 7, f32, 0]
        - [magnetic_field, 11, f32, 3]
        - [angular_velocity, 23, f32, 3]
        - [linear_acceleration, 35, f32, 3]
        - [orientation, 47, f32, 4]
    pelvis:
      size: 10
      fields:
        - [medulla_counter, 0, u8, 0]
        - [medulla_cpu_load, 1, u16, 0]
        - [bleeder_state, 3, u8, 0]
        - [left_reed_switch_state, 4, u8, 0]
        - [right_reed_switch_state, 5, u8, 0]
        - [vtm_temperature, 6, f32, 0]
    cassie_out_t:
      size: 697
      fields:
        - [ether_cat_status, 0, i32, 6]
        - [ether_cat_notifications, 24, i32, 21]
        - [task_execution_time, 108, f32, 0]
        - [overload_counter, 112, u32, 0]
        - [cpu_temperature, 116, f32, 0]
        - [battery, 120, battery, 0]
        - [radio, 193, radio, 0]
        - [vector_nav, 259, vector_nav, 0]
        - [pelvis, 322, pelvis, 0]
        - [left_leg, 332, leg, 0]
        - [right_leg, 510, leg, 0]
        - [is_calibrated, 688, u8, 0]
        - [messages, 689, i16, 4]
    cassie_user_in_t:
      size: 58
      fields:
        - [torque, 0, f32, 10]
        - [telemetry, 40, i16, 9]
