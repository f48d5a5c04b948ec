# As daemon_load_realtime.yaml, and the latency path pinned to CPU 1, the estimator and the
# camera tracker to CPU 0 (a 2-core machine): the pose thread never waits for licd's own
# updates, only for what else runs on CPU 1 at a higher priority (nothing here). The IMU
# source and the pose thread share a CPU: the wake-up is a same-CPU preemption, and a
# hypervisor stall of the other vCPU cannot come between them (docs/licd.md "Measured").
# lock_memory: the same latency with true here (no swap, no memory pressure), but 366 MB
# resident instead of 99 MB (every thread stack and malloc arena locked in).
realtime:
  lock_memory: false
  poses: {priority: 30, cpus: [1]}
  imu: {priority: 28, cpus: [1]}
  outputs: {priority: 25, cpus: [1]}
  lidar: {priority: 20, cpus: [1]}
  camera: {priority: 2, cpus: [0]}
  estimator: {priority: 1, cpus: [0]}
