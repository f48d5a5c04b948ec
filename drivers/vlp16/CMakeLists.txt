# licd_vlp16: Velodyne VLP-16 / Puck Hi-Res wire format, decoder, sweep assembly and sources.
add_library(licd_vlp16 STATIC
  src/wire.cpp
  src/decoder.cpp
  src/time.cpp
  src/sweep.cpp
  src/nmea.cpp
  src/driver.cpp
  src/file_sources.cpp
  src/udp_source.cpp
)
add_library(licd::vlp16 ALIAS licd_vlp16)
target_include_directories(licd_vlp16 PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(licd_vlp16
  PUBLIC licd::core
  PRIVATE licd::driver_common Boost::boost PkgConfig::PCAP spdlog::spdlog)
licd_set_warnings(licd_vlp16)
