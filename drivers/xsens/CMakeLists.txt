# licd_xsens: Xsens MTi — Xbus framing, MTData2 codec, IMU conversion, device control,
# serial and file sources. Depends only on licd_core (measurement types) and the host clock.
add_library(licd_xsens STATIC
  src/xbus.cpp
  src/mtdata2.cpp
  src/mtdata2_json.cpp
  src/imu_converter.cpp
  src/device_control.cpp
  src/stream_decoder.cpp
  src/file_source.cpp
  src/serial_source.cpp
)
add_library(licd::xsens ALIAS licd_xsens)
target_include_directories(licd_xsens PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(licd_xsens PUBLIC licd::core PRIVATE licd::driver_common Boost::boost spdlog::spdlog PkgConfig::PCAP)
licd_set_warnings(licd_xsens)
