# bench_daemon_load's real-time profile (LICD_BENCH_REALTIME=this file): the `realtime:`
# section of config/licd.yaml. The latency path (IMU source -> pose thread -> datagram) runs at
# the top SCHED_FIFO priorities, above everything else on the machine; the estimator and the
# camera tracker (4-8 ms bursts) at the lowest FIFO priorities, so they keep up with the
# sensors against the machine's SCHED_OTHER load but always yield to the latency path.
realtime:
  lock_memory: true
  poses: {priority: 30}       # pose thread: propagation + UDP / MAVLink sends
  imu: {priority: 28}         # the IMU driver (the replay thread in a replay)
  outputs: {priority: 25}     # CAN cycle
  lidar: {priority: 20}
  camera: {priority: 2}       # camera driver and KLT tracker
  estimator: {priority: 1}
