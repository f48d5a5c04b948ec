# licd daemon configuration (example). Every key is optional unless marked "required"; the
# values below are the defaults. Unknown keys, wrong types and out-of-range values stop the
# daemon at start with an error naming the key, e.g.
#   outputs.udp[1].port: expected integer in 1..65535, got "abc"
# Frames and units follow core/include/licd/core/conventions.hpp (SI; quaternions w, x, y, z).

sensors:
  imu:                      # Xsens MTi over a serial port
    enabled: true
    device: /dev/xsens      # the udev rule systemd/60-licd-xsens.rules creates this link
    baud: 921600            # 9600..4000000
    rate_hz: 400            # expected sample rate, 1..2000; a delivered rate >10 % off is warned
                            # (and its recovery noted); status imu.measured_rate_hz
    queue: {capacity: 4096, drop: newest}   # drop: newest | oldest (when the estimator lags)
  lidar:                    # Velodyne VLP-16 over UDP
    enabled: true
    bind_address: 0.0.0.0
    data_port: 2368
    position_port: 8308
    source_address: ""      # accept only this sender; "": lock onto the first one. Others are
                            # rejected, counted (status lidar.filtered) and logged once
    queue: {capacity: 16, drop: oldest}
  camera:
    enabled: false
    device: /dev/video0
    width: 752
    height: 480
    fps: 20
    calibration: ""         # Kalibr camchain (intrinsics, distortion); required with the camera on
    name: cam0              # the camera's entry in the camchain
    queue: {capacity: 8, drop: oldest}   # images to the tracker, and feature frames to the estimator

# The rig: calibration priors and noise as the estimator uses them, in every mode (live,
# --replay, lic-replay). A key written here replaces the estimator's value (its `estimator:` key,
# e.g. estimator.lidar.calibration.p_IinL, or its default: config/estimator/simulation.yaml);
# writing the same quantity in both places is an error. The values below are those of a rig
# whose sensors sit at the IMU; replace them with the rig's calibration (or delete them to keep
# the estimator's). Whether each is refined online: estimator.<sensor>.calibration.estimate_*.
extrinsics:                 # p_inX = R_ItoX * p_inI + p_IinX   (estimator: <sensor>.calibration.R_XtoI, p_IinX, dt_XtoI)
  lidar:
    q_ItoL_wxyz: [1, 0, 0, 0]
    p_IinL: [0, 0, 0]       # m, each within +-10
    dt_LtoI: 0.0            # s: t_imu = t_lidar + dt_LtoI
  camera:
    q_ItoC_wxyz: [0.5, 0.5, -0.5, 0.5]   # optical axis along IMU x (the estimator's nominal R_CtoI)
    p_IinC: [0, 0, 0]
    dt_CtoI: 0.0            # s: t_imu = t_cam + dt_CtoI

noise:                      # (estimator: imu.accel_noise_density, gyro_noise_density,
  imu:                      #  accel_random_walk, gyro_random_walk; lidar.point_noise_m; camera.pixel_noise_px)
    sigma_a: 2.0e-3         # m/s^2/sqrt(Hz)
    sigma_g: 1.6968e-4      # rad/s/sqrt(Hz)
    sigma_ba: 3.0e-3        # m/s^3/sqrt(Hz)
    sigma_bg: 1.9393e-5     # rad/s^2/sqrt(Hz)
  lidar: {sigma_point: 0.03}   # m
  camera: {sigma_pixel: 1.0}   # px

# The vehicle body frame B that every output reports (UDP, MAVLink, CAN, docs/daemon-outputs.md):
# p_inB = R_ItoB * p_inI + p_IinB. Poses, velocities (with the lever arm's term) and covariances
# are published for B; MAVLink's BODY_FRD is B's forward-right-down (B itself forward-left-up).
# The estimator's trajectory files (--trajectory-out) stay the IMU's.
output_frame:
  q_ItoB_wxyz: [1, 0, 0, 0]
  p_IinB: [0, 0, 0]         # m: the IMU's origin in B

# Estimator options (the keys of config/estimator/*.yaml), validated by the estimator itself.
# The sensors' `enabled` switches above decide which sensors the estimator uses (its own
# camera.enabled / lidar.enabled are overridden); an estimator-only file given as --config uses
# its own switches.
# (licd/core/estimator/config.hpp); errors read "estimator: key 'camera.pixel_noise_px': ...".
estimator: {}

outputs:
  udp:                      # licd pose datagrams (docs/pose-protocol.md)
    - host: 127.0.0.1       # required
      port: 5600            # required, 1..65535
      format: binary        # binary | json
      # auth_key: /etc/licd/pose.key   # HMAC-SHA256 trailer on each datagram (binary only): a
      #                                # 0600 file, or credential:NAME for a systemd credential
    - host: 239.255.76.67   # multicast group
      port: 5601
      format: json
      multicast_ttl: 1      # 0..255
      multicast_interface: ""   # IPv4 address of the outgoing interface; "" = default route
  # MAVLink companion links (docs/autopilots.md): ODOMETRY (331) out, HEARTBEAT at 1 Hz,
  # TIMESYNC answered and run, HEARTBEAT / TIMESYNC / STATUSTEXT read on the same socket/port.
  # Default: UDP discovery on 14540, the port PX4 sends its onboard (companion) link to: PX4
  # SITL's offboard instance (it listens on 14580 and sends to 14540) and PX4 over Ethernet as
  # PX4's guide sets it up (MAV_2_REMOTE_PRT = MAV_2_UDP_PRT = 14540). licd answers to the
  # address the autopilot's HEARTBEAT came from. (14540 as a *destination*, the old default, is
  # where PX4 sends, not where it listens.) A Pixhawk wired to the companion is usually on
  # TELEM2 at 921600 baud: the serial entry below (PX4: MAV_1_CONFIG = TELEM 2, MAV_1_MODE =
  # Onboard, SER_TEL2_BAUD = 921600; ArduPilot: SERIAL2_PROTOCOL = 2, SERIAL2_BAUD = 921).
  mavlink:
    - transport: udp        # udp | serial
      bind_port: 14540      # discovery: listen here, send to whoever sends an autopilot HEARTBEAT
      bind_address: 0.0.0.0
      # host: 127.0.0.1     # or a fixed peer (host + port; e.g. PX4 SITL's 14580)
      # port: 14580
      system_id: 0          # 0: the autopilot's own (MAVLink's convention for its components)
      component_id: 197     # MAV_COMP_ID_VISUAL_INERTIAL_ODOMETRY
      rate_hz: 50           # 1..1000 (30-50 Hz typical; >= the IMU rate sends every pose)
      messages: odometry    # odometry | vision (VISION_POSITION/SPEED_ESTIMATE) | both
      signing_key_file: ""  # MAVLink 2 signing: 32 bytes or 64 hex digits, mode 0600; "" = off
      signing_credential: ""  # or a systemd credential (LoadCredential=NAME:PATH in the unit)
      signing_link_id: 0
    # - {transport: serial, device: /dev/ttyTHS1, baud: 921600, flow_control: true}  # TELEM2
  can: []                   # e.g. [{interface: can0, fd: false, cycle_ms: 20}]; frames: config/licd.dbc

realtime:                   # needs CAP_SYS_NICE + CAP_IPC_LOCK: systemd/licd-realtime.conf
  lock_memory: false        # mlockall: no page faults on the pose path
  # SCHED_FIFO priority 1..99 (0 = normal scheduling) and CPU affinity per thread. For the
  # 1 ms IMU -> pose datagram goal on a loaded machine (docs/licd.md "Measured";
  # tools/bench/daemon_load_realtime_pinned.yaml): imu and poses on one CPU, poses above imu
  # (poses 30, imu 28, outputs 25, lidar 20: cpus [1]); estimator and camera on the other(s)
  # at the lowest priorities (camera 2, estimator 1: cpus [0]), so their ms-long updates
  # never delay a pose. lock_memory made no difference there (no swap) and costs ~270 MB.
  poses: {priority: 0, cpus: []}      # IMU-rate poses; sends the UDP / MAVLink datagrams
  imu: {priority: 0, cpus: []}        # IMU driver (the replay thread in a replay)
  lidar: {priority: 0, cpus: []}
  camera: {priority: 0, cpus: []}     # camera driver and tracker
  estimator: {priority: 0, cpus: []}
  outputs: {priority: 0, cpus: []}    # CAN cycle

status:
  socket: /run/licd/status.sock   # `licd status` asks here (Unix datagram socket)
  sensor_timeout_s: 0.5           # a silent sensor is reported lost after this long
  contribution_window_s: 1.0      # pose records' sensor bits: a LiDAR / camera update this
                                  # recent (filter time) counts as contributing

health:                           # monitors and state machine: docs/health.md
  max_speed_mps: 50               # |v| beyond: lost (velocity_bound)
  max_accel_bias: 2.0             # m/s^2, |b_a| beyond: lost (bias_bound)
  max_gyro_bias: 0.2              # rad/s, |b_g| beyond: lost (bias_bound)
  max_position_sigma_m: 1.0       # largest position 1-sigma beyond: degraded (covariance_growth)
  lost_position_sigma_m: 10.0     # ... beyond: lost
  rejection_window_s: 2.0         # chi-square rejection rate per sensor over this filter time
  max_rejection_rate: 0.6         # fraction rejected beyond: degraded (chi2_rejections)
  min_rejection_candidates: 20    # judged only over at least this many candidates
  min_features: 10                # camera: fewer tracked features ...
  starvation_s: 1.0               # ... this long: degraded (feature_starvation)
  fault_hold_s: 1.0               # a LiDAR / camera fault stays reported this long after its last sign
  imu_only_timeout_s: 1.0         # only the IMU contributing this long: degraded (imu_only), MAVLink quality 0
  recovery_hold_s: 2.0            # after a re-initialization: recovering this long
  frozen_frames: 3                # identical images in a row: camera_frozen (not fused)
  dark_mean: 8.0                  # mean intensity (0..255) below: camera_dark (not fused)
