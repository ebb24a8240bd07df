rosbag2_bagfile_information:
  compression_format: ''
  compression_mode: ''
  custom_data:
    uvms_sim_ros.dropped_messages: '0'
    uvms_sim_ros.namespace: /uvms
    uvms_sim_ros.run_info: "format: 1\nversion: 0.1.0\nsource: node\nnamespace: /uvms\n\
      dt: 0.0005\nsteps_per_control: 20\nt0: 0.0\ninitial_state: [0.0, 0.0, 0.0, 1.0,
      0.0, 0.0, 0.0, 1.5707963267948966, 0.0, 1.5707963267948966,\n  0.0, 0.0, 0.0,
      0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]\nparams:\n\
      \  coupling: full\n  joint: hysteretic\n  rotor: spong\n  gear: consistent\n\
      \  hull_added_mass_coriolis: true\n  vehicle_buoyancy: trim\n  link_buoyancy:
      neutral\n  hydrodynamics: true\n  quadratic_drag: true\n  viv_hull: true\n \
      \ viv_links: false\n  viv_formula: standard\n  friction: true\n  bw_variant:
      standard\n  rho: 1000.0\n  g: 9.81\n  current: [0.0, 0.0, 0.0]\n  m_v: 53.97\n\
      \  l_v: 1.1\n  d_v: 0.25\n  J_G: [0.34, 3.71, 3.71]\n  r_g: [0.0, 0.0, 0.0]\n\
      \  r_b: [0.0, 0.0, 0.015]\n  hull_damping: [0.01, 0.01, 0.01, 0.02, 0.02, 0.02]\n\
      \  C_d: 1.25\n  C_d_axial: 1.25\n  C_l: 1.15\n  St: 2.0\n  viv_phase0: 0.0\n\
      \  added_mass_axial_factor: 0.1\n  m_link: [1.5708, 1.5708]\n  l_link: [0.2,
      0.2]\n  d_link: [0.025, 0.025]\n  l_c: [0.1, 0.1]\n  I_link: [0.01, 0.01]\n\
      \  s_u: 0.25\n  s_v: 0.0\n  s_w: -0.125\n  m_a: [0.2, 0.2]\n  J_a: [0.0001,
      0.0001]\n  J_t_ratio: 0.5\n  c_alpha: [0.02, 0.02]\n  c_beta: [0.02, 0.02]\n\
      \  N: 1.0\n  k_l: 0.6\n  c_j: 0.2\n  bw_A: 1.0\n  bw_a: 161.0\n  bw_b: 0.1\n\
      \  bw_n: 2.1\n  bw_sigma: 0.5\n  bw_kappa: 0.0\n  F_C: 0.01\n  F_S: 0.01\n \
      \ v_s: 0.1\n  mu_s: 0.1\n  lambda_f: 0.5\n  k_m: 0.0\n  position0: [0.0, 0.0,
      0.0]\n  euler0: [0.0, 0.0, 0.0]\n  alpha0: [1.5707963267948966, 0.0]\n  dt:
      0.0005\nextra:\n  node: {publish_rate: 100.0, real_time_factor: 1.0, command_timeout:
      0.5, frame_prefix: '',\n    world_frame: world, base_frame: base_link, ee_frame:
      end_effector, record_path: reference_bag,\n    record_storage: mcap, demo: '',
      duration: 3.0, status_rate: 1.0, max_force: 1000.0,\n    max_torque: 500.0,
      max_motor_torque: 10.0, max_current: 5.0}\n  node_name: uvms_sim\n"
  duration:
    nanoseconds: 3000000000
  files:
  - duration:
      nanoseconds: 3000000000
    message_count: 1449
    path: reference_bag.mcap
    starting_time:
      nanoseconds_since_epoch: 0
  message_count: 1449
  relative_file_paths:
  - reference_bag.mcap
  ros_distro: rosbags
  starting_time:
    nanoseconds_since_epoch: 0
  storage_identifier: mcap
  topics_with_message_count:
  - message_count: 1
    topic_metadata:
      name: /uvms/run_info
      offered_qos_profiles: []
      serialization_format: cdr
      type: std_msgs/msg/String
      type_description_hash: 
        RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18
  - message_count: 61
    topic_metadata:
      name: /uvms/applied_input
      offered_qos_profiles: []
      serialization_format: cdr
      type: uvms_sim_ros/msg/AppliedInput
      type_description_hash: 
        RIHS01_a132d8530951f388b9305a2a673e2f79fb22062003896b472ed4e1c2994f68d7
  - message_count: 301
    topic_metadata:
      name: /clock
      offered_qos_profiles: []
      serialization_format: cdr
      type: rosgraph_msgs/msg/Clock
      type_description_hash: 
        RIHS01_692f7a66e93a3c83e71765d033b60349ba68023a8c689a79e48078bcb5c58564
  - message_count: 301
    topic_metadata:
      name: /uvms/joint_states
      offered_qos_profiles: []
      serialization_format: cdr
      type: sensor_msgs/msg/JointState
      type_description_hash: 
        RIHS01_a13ee3a330e346c9d87b5aa18d24e11690752bd33a0350f11c5882bc9179260e
  - message_count: 301
    topic_metadata:
      name: /uvms/odom
      offered_qos_profiles: []
      serialization_format: cdr
      type: nav_msgs/msg/Odometry
      type_description_hash: 
        RIHS01_3cc97dc7fb7502f8714462c526d369e35b603cfc34d946e3f2eda2766dfec6e0
  - message_count: 301
    topic_metadata:
      name: /uvms/end_effector/pose
      offered_qos_profiles: []
      serialization_format: cdr
      type: geometry_msgs/msg/PoseStamped
      type_description_hash: 
        RIHS01_10f3786d7d40fd2b54367835614bff85d4ad3b5dab62bf8bca0cc232d73b4cd8
  - message_count: 61
    topic_metadata:
      name: /uvms/cmd/wrench
      offered_qos_profiles: []
      serialization_format: cdr
      type: geometry_msgs/msg/WrenchStamped
      type_description_hash: 
        RIHS01_8dc3deaf06b2ab281f9f9a742a8961c328ca7cec16e3fd6586d3a5c83fa78f77
  - message_count: 61
    topic_metadata:
      name: /uvms/cmd/motor_torque
      offered_qos_profiles: []
      serialization_format: cdr
      type: std_msgs/msg/Float64MultiArray
      type_description_hash: 
        RIHS01_1025ddc6b9552d191f89ef1a8d2f60f3d373e28b283d8891ddcc974e8c55397f
  - message_count: 61
    topic_metadata:
      name: /uvms/cmd/current
      offered_qos_profiles: []
      serialization_format: cdr
      type: geometry_msgs/msg/Vector3Stamped
      type_description_hash: 
        RIHS01_d4829622288cbb443886e7ea94ea5671a3b1be6bab4ad04224432a65f7d7887a
  version: 9
