# lic-inspect: decodes sensor captures to text (CSV / JSON lines) for checks and debugging.
# One executable, one translation unit per sensor family.
add_executable(lic-inspect
  main.cpp
  inspect_vlp16.cpp
  inspect_xsens.cpp
)
target_link_libraries(lic-inspect PRIVATE licd::vlp16 licd::xsens licd::version CLI11::CLI11)
target_include_directories(lic-inspect PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
licd_set_warnings(lic-inspect)
install(TARGETS lic-inspect RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
