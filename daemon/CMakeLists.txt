# licd daemon layer: outputs (pose record, UDP datagram, MAVLink, CAN) and the daemon's support
# pieces (configuration, queues, logging, systemd, status, real time). Depends on licd_core.
find_package(Threads REQUIRED)

add_subdirectory(pipeline)  # licd_pipeline: decoders, camera front end, estimator feeding

# Boost.Asio 1.74's scheduler trips g++ 12's -Wnull-dereference after inlining (a false
# positive inside the library); silence it only in the files that include Asio.
set(LICD_ASIO_SOURCES src/udp_sender.cpp src/pose_outputs.cpp tools/lic_subscribe.cpp)
set_source_files_properties(${LICD_ASIO_SOURCES} PROPERTIES COMPILE_OPTIONS -Wno-null-dereference)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)

# licd_outputs: pose encoders and the transports that send them. No threads of its own.
add_library(licd_outputs STATIC
  src/pose_datagram.cpp
  src/pose_auth.cpp
  src/pose_stream_checker.cpp
  src/udp_sender.cpp
  src/mavlink_odometry.cpp
  src/mavlink_wire.cpp
  src/mavlink_messages.cpp
  src/mavlink_timesync.cpp
  src/euler.cpp
  src/can_encoder.cpp
  src/body_frame.cpp
  src/socketcan_writer.cpp
)
add_library(licd::outputs ALIAS licd_outputs)
target_include_directories(licd_outputs PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# libcrypto: SHA-256 for MAVLink 2 message signing, HMAC-SHA256 of the pose datagrams.
pkg_check_modules(LIBCRYPTO REQUIRED IMPORTED_TARGET libcrypto)
target_link_libraries(licd_outputs PUBLIC licd::core Boost::boost Threads::Threads PRIVATE PkgConfig::LIBCRYPTO)
licd_set_warnings(licd_outputs)

# licd_daemon_support: configuration, queues, logging, systemd, status, real time.
add_library(licd_daemon_support STATIC
  src/daemon_config.cpp
  src/health.cpp
  src/log.cpp
  src/systemd_notify.cpp
  src/status_board.cpp
  src/instance_lock.cpp
  src/realtime.cpp
  src/pose_outputs.cpp
  src/mavlink_link.cpp
  src/mavlink_companion.cpp
)
add_library(licd::daemon_support ALIAS licd_daemon_support)
target_include_directories(licd_daemon_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(licd_daemon_support PUBLIC licd::core licd::outputs yaml-cpp Boost::boost Threads::Threads
                                          PRIVATE licd::driver_common PkgConfig::SYSTEMD licd::xsens)
licd_set_warnings(licd_daemon_support)

# lic-subscribe: prints and checks a pose stream.
add_executable(lic-subscribe tools/lic_subscribe.cpp)
target_link_libraries(lic-subscribe PRIVATE licd::outputs licd::version CLI11::CLI11)
licd_set_warnings(lic-subscribe)
install(TARGETS lic-subscribe RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# Installation of the service: unit, udev rule, configuration, CAN DBC, protocol docs.
# (The licd binary's own install() rule is added with its main.)
set(LICD_SYSTEMD_UNIT_DIR "${CMAKE_INSTALL_PREFIX}/lib/systemd/system" CACHE PATH
    "Where licd.service is installed")
set(LICD_UDEV_RULES_DIR "${CMAKE_INSTALL_PREFIX}/lib/udev/rules.d" CACHE PATH
    "Where the Xsens udev rule is installed (udev reads /usr/lib/udev/rules.d and /etc/udev/rules.d)")
set(LICD_CONFIG_DIR "${CMAKE_INSTALL_FULL_SYSCONFDIR}/licd")
# The unit in systemd/ names /usr/bin/licd and /etc/licd; rewrite for this install prefix.
file(READ ${PROJECT_SOURCE_DIR}/systemd/licd.service licd_unit)
string(REPLACE "/usr/bin/licd" "${CMAKE_INSTALL_FULL_BINDIR}/licd" licd_unit "${licd_unit}")
string(REPLACE "/etc/licd/" "${LICD_CONFIG_DIR}/" licd_unit "${licd_unit}")
string(REPLACE "/usr/share/doc/licd/" "${CMAKE_INSTALL_FULL_DOCDIR}/" licd_unit "${licd_unit}")
file(GENERATE OUTPUT ${CMAKE_BINARY_DIR}/systemd/licd.service CONTENT "${licd_unit}")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/systemd/licd.service)
install(FILES ${CMAKE_BINARY_DIR}/systemd/licd.service DESTINATION ${LICD_SYSTEMD_UNIT_DIR})
install(FILES ${PROJECT_SOURCE_DIR}/systemd/60-licd-xsens.rules DESTINATION ${LICD_UDEV_RULES_DIR})
install(FILES ${PROJECT_SOURCE_DIR}/config/licd.yaml DESTINATION ${LICD_CONFIG_DIR})
install(FILES ${PROJECT_SOURCE_DIR}/config/licd.dbc DESTINATION ${CMAKE_INSTALL_DATADIR}/licd)
install(FILES ${PROJECT_SOURCE_DIR}/systemd/licd-realtime.conf ${PROJECT_SOURCE_DIR}/systemd/licd-can.conf
              ${PROJECT_SOURCE_DIR}/docs/pose-protocol.md
        DESTINATION ${CMAKE_INSTALL_DOCDIR})

# licd: the daemon (app/: drivers' threads, estimator loop, modes; main.cpp parses arguments).
add_executable(licd app/main.cpp app/app.cpp app/check_config.cpp app/pipeline.cpp app/pose_thread.cpp
                    app/drivers.cpp app/process_control.cpp app/camera_damage.cpp)
target_link_libraries(licd PRIVATE licd::daemon_support licd::outputs licd::pipeline licd::core licd::vlp16 licd::xsens
                                   licd::recording licd::driver_common licd::camera_io licd::vision licd::trajectory_io
                                   licd::version CLI11::CLI11 yaml-cpp)
target_include_directories(licd PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/app)
licd_set_warnings(licd)
install(TARGETS licd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
