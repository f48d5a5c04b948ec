# tests/recording
licd_add_test(test_recording_pcap_writers SOURCES test_pcap_writers.cpp
              LIBS licd::recording PkgConfig::PCAP)
licd_add_test(test_recording_manifest SOURCES test_manifest.cpp LIBS licd::recording)
licd_add_test(test_clock_translator SOURCES test_clock_translator.cpp LIBS licd::driver_common)
licd_add_test(test_recording_reader SOURCES test_recording_reader.cpp LIBS licd::recording)
licd_add_test(test_recorder SOURCES test_recorder.cpp LIBS licd::recording)
licd_add_test(test_trajectory_io SOURCES test_trajectory_io.cpp LIBS licd::trajectory_io)
licd_add_test(test_recording_file_modes SOURCES test_file_modes.cpp LIBS licd::recording)
licd_add_test(test_replay_source SOURCES test_replay_source.cpp LIBS licd::recording)
