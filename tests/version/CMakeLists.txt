# tests/version: `--version` of licd and every tool names the program, the project version, the
# git commit and the build type (licd_version), and exits 0.
foreach(program licd lic-inspect lic-sim lic-replay lic-eval lic-observability lic-subscribe)
  if(TARGET ${program})
    add_test(NAME version_${program} COMMAND ${program} --version)
    string(REPLACE "." "\\." version_regex "${PROJECT_VERSION}")
    set_tests_properties(version_${program} PROPERTIES TIMEOUT 60 PASS_REGULAR_EXPRESSION
      "^${program} ${version_regex}\ngit commit ([0-9a-f]+(-dirty)?|unknown), build type ${CMAKE_BUILD_TYPE}, ")
  endif()
endforeach()
