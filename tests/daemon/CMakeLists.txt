# tests/daemon: outputs, configuration and the daemon's support pieces.
licd_add_test(test_daemon_outputs
  SOURCES test_pose_datagram.cpp test_pose_auth.cpp test_udp_sender.cpp test_mavlink_odometry.cpp test_can_encoder.cpp
          test_mavlink_wire.cpp test_mavlink_timesync.cpp
  LIBS licd::outputs)
licd_add_test(test_daemon_support
  SOURCES test_daemon_config.cpp test_sensor_queue.cpp test_daemon_runtime.cpp test_pose_outputs.cpp
          test_sensor_health.cpp test_health.cpp test_body_frame.cpp test_mavlink_companion.cpp test_rate_monitor.cpp
  LIBS licd::daemon_support licd::outputs)
# Boost.Asio 1.74 trips g++ 12's -Wnull-dereference (see daemon/CMakeLists.txt).
set_source_files_properties(test_udp_sender.cpp output_fixture.cpp test_pose_outputs.cpp
                            PROPERTIES COMPILE_OPTIONS -Wno-null-dereference)

# Bytes from licd's encoders for the third-party decoders below.
add_executable(licd_output_fixture output_fixture.cpp)
target_link_libraries(licd_output_fixture PRIVATE licd::outputs)
target_include_directories(licd_output_fixture PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(licd_output_fixture PRIVATE LICD_FIXTURE_HAS_CAN)
licd_set_warnings(licd_output_fixture)

set(run_if ${CMAKE_CURRENT_SOURCE_DIR}/run_if_available.sh)

# MAVLink ODOMETRY decoded by node-mavlink (npm, installed by scripts/install-deps.sh).
add_test(NAME daemon_mavlink_node_decoder
         COMMAND ${run_if} node ${CMAKE_CURRENT_SOURCE_DIR}/js/decode_mavlink.js
                 $<TARGET_FILE:licd_output_fixture>)
set_tests_properties(daemon_mavlink_node_decoder PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 60)

# lic-subscribe receives a loopback stream, checks CRCs and sequence gaps, and with --key
# rejects forged and unauthenticated datagrams.
add_test(NAME daemon_lic_subscribe_loopback
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/lic_subscribe_loopback.sh
                 $<TARGET_FILE:lic-subscribe> $<TARGET_FILE:licd_output_fixture>
                 ${PROJECT_SOURCE_DIR}/fuzz/seeds/fuzz_pose_datagram/v1_datagram.bin)
set_tests_properties(daemon_lic_subscribe_loopback PROPERTIES TIMEOUT 60)

# CAN frames decoded by canmatrix (Debian python3-canmatrix) against config/licd.dbc.
add_test(NAME daemon_can_dbc_canmatrix
         COMMAND ${run_if} /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/decode_can_dbc.py
                 ${PROJECT_SOURCE_DIR}/config/licd.dbc $<TARGET_FILE:licd_output_fixture>)
set_tests_properties(daemon_can_dbc_canmatrix PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 60)

# systemd unit: `systemd-analyze verify` clean, `security --offline=yes` exposure <= 1.5 (2.0 with
# the real-time drop-in, 1.7 with the CAN one), IPAddressDeny=any; the installed
# (prefix-rewritten) unit is checked as well.
add_test(NAME daemon_systemd_unit
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_systemd_unit.sh
                 ${PROJECT_SOURCE_DIR}/systemd/licd.service ${PROJECT_SOURCE_DIR}/systemd/licd-realtime.conf
                 ${PROJECT_SOURCE_DIR}/systemd/licd-can.conf)
add_test(NAME daemon_systemd_unit_installed
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_systemd_unit.sh
                 ${CMAKE_BINARY_DIR}/systemd/licd.service ${PROJECT_SOURCE_DIR}/systemd/licd-realtime.conf
                 ${PROJECT_SOURCE_DIR}/systemd/licd-can.conf)
set_tests_properties(daemon_systemd_unit daemon_systemd_unit_installed PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)

# cmake --install puts unit, udev rule, configuration and DBC in place (into a scratch prefix).
add_test(NAME daemon_install_layout
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_install.sh ${CMAKE_COMMAND} ${CMAKE_BINARY_DIR})
set_tests_properties(daemon_install_layout PROPERTIES TIMEOUT 120)

# licd end to end: replay to a UDP subscriber, same trajectory as the single-threaded path,
# configuration errors, sensor loss and recovery.
licd_add_test(test_licd_e2e SOURCES test_licd_replay.cpp
  LIBS licd::daemon_support licd::outputs licd::core licd::recording licd::xsens licd::vlp16 licd::driver_common
       licd::toolkit)
target_include_directories(test_licd_e2e PRIVATE ${PROJECT_SOURCE_DIR}/tests/vlp16)
target_compile_definitions(test_licd_e2e PRIVATE LICD_EXE="$<TARGET_FILE:licd>")
add_dependencies(test_licd_e2e licd)
if(TARGET lic-replay)
  target_compile_definitions(test_licd_e2e PRIVATE LICD_REPLAY_EXE="$<TARGET_FILE:lic-replay>")
  add_dependencies(test_licd_e2e lic-replay)
endif()
if(TARGET lic-sim)
  target_compile_definitions(test_licd_e2e PRIVATE LICD_SIM_EXE="$<TARGET_FILE:lic-sim>")
  add_dependencies(test_licd_e2e lic-sim)
endif()
licd_add_test(test_licd_live SOURCES test_licd_live.cpp
  LIBS licd::daemon_support licd::outputs licd::vlp16 licd::xsens licd::recording)
target_include_directories(test_licd_live PRIVATE ${PROJECT_SOURCE_DIR}/tests/vlp16)
target_compile_definitions(test_licd_live PRIVATE LICD_EXE="$<TARGET_FILE:licd>")
add_dependencies(test_licd_live licd)
# Hardware in the loop (issue 6): lic-sim --live into licd's UDP socket and a socat pty pair,
# poses checked against lic-sim's ground truth.
if(TARGET lic-sim AND TARGET licd_eval)
  licd_add_test(test_licd_hil SOURCES test_licd_hil.cpp
    LIBS licd::daemon_support licd::outputs licd::recording licd::xsens licd::eval licd::toolkit)
  target_compile_definitions(test_licd_hil PRIVATE LICD_EXE="$<TARGET_FILE:licd>" LICD_SIM_EXE="$<TARGET_FILE:lic-sim>")
  add_dependencies(test_licd_hil licd lic-sim)
endif()

# SocketCAN in a user-mode Linux guest: licd's CAN output on vcan0, decoded by canmatrix.
add_subdirectory(can_vm)
# licd --replay of a EuRoC folder (the real V1_01 slice) against lic-replay.
if(TARGET lic-replay)
  licd_add_test(test_licd_dataset SOURCES test_licd_dataset.cpp
    LIBS licd::daemon_support licd::outputs licd::recording licd::xsens licd::toolkit yaml-cpp)
  target_compile_definitions(test_licd_dataset PRIVATE LICD_EXE="$<TARGET_FILE:licd>"
                                                       LICD_REPLAY_EXE="$<TARGET_FILE:lic-replay>")
  add_dependencies(test_licd_dataset licd lic-replay)
endif()

# MAVLink companion end to end (issue 16): licd --replay with its MAVLink link to a node-mavlink
# test autopilot (tests/daemon/js/mavlink_autopilot.js) over UDP and over a socat pty pair.
# ~15 s per run (the offset goal is read 10 s after the link starts): UDP, serial pty, UDP signed.
licd_add_test(test_licd_mavlink SOURCES test_licd_mavlink.cpp
  LIBS licd::daemon_support licd::outputs licd::recording licd::xsens)
target_compile_definitions(test_licd_mavlink PRIVATE LICD_EXE="$<TARGET_FILE:licd>")
add_dependencies(test_licd_mavlink licd)

# licd check-config, exit statuses, --version (the executable, as an operator runs it).
licd_add_test(test_licd_check_config SOURCES test_licd_check_config.cpp
  LIBS licd::daemon_support licd::outputs licd::recording licd::xsens)
target_compile_definitions(test_licd_check_config PRIVATE LICD_EXE="$<TARGET_FILE:licd>"
                           LICD_PROJECT_VERSION="${PROJECT_VERSION}" LICD_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
add_dependencies(test_licd_check_config licd)

# One rig configuration (issue 14): every extrinsic and noise value of licd.yaml changes the
# trajectory in lic-replay and licd --replay; lic-replay's default sensors follow the config.
if(TARGET lic-replay AND TARGET lic-sim AND LICD_PYTHON3)
  add_test(NAME daemon_rig_config_reaches_estimator
           COMMAND ${LICD_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/e2e_rig_config.py
                   $<TARGET_FILE:lic-sim> $<TARGET_FILE:lic-replay> $<TARGET_FILE:licd>
                   ${CMAKE_CURRENT_BINARY_DIR}/e2e_rig_config)
  set_tests_properties(daemon_rig_config_reaches_estimator PROPERTIES TIMEOUT 600)
endif()

# LiDAR time running backwards: counted, described, not taken as liveness.
licd_add_test(test_lidar_input SOURCES test_lidar_input.cpp LIBS licd::pipeline)
target_include_directories(test_lidar_input PRIVATE ${PROJECT_SOURCE_DIR}/tests/vlp16)
