# tests for devices/ (issue 5). Capture tests read ../shared/fixtures/vive at
# run time and exit 77 (skipped) when it is absent.
find_package(ZLIB REQUIRED)
deixis_add_test(devices_parsers_test SOURCES parsers_test.cpp LIBS deixis::devices ZLIB::ZLIB)
deixis_add_test(devices_pcap_test SOURCES pcap_test.cpp LIBS deixis::devices ZLIB::ZLIB)
deixis_add_test(devices_files_test SOURCES files_test.cpp LIBS deixis::devices ZLIB::ZLIB)
deixis_add_test(devices_motion_test SOURCES motion_test.cpp LIBS deixis::devices)
deixis_add_test(devices_captures_test SOURCES captures_test.cpp LIBS deixis::devices)
deixis_add_test(devices_realtime_test SOURCES realtime_test.cpp alloc_counter.cpp LIBS deixis::devices ${CMAKE_DL_LIBS} Threads::Threads)
deixis_add_test(devices_cli_test SOURCES cli_test.cpp LIBS nlohmann_json::nlohmann_json)
add_dependencies(devices_cli_test deixis)
deixis_add_test(devices_transport_test SOURCES transport_test.cpp LIBS deixis::devices ZLIB::ZLIB)
