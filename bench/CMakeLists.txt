find_package(benchmark REQUIRED)
# One benchmark program per source folder; see bench/README.md for figures.

# Engine: window forward, Retargeter frame, input row (bench/README.md, "## Engine").
add_executable(bench_engine bench_engine.cpp)
target_link_libraries(bench_engine PRIVATE benchmark::benchmark benchmark::benchmark_main
                      deixis::engine deixis::weights deixis_warnings)

# The engine timed call by call (the statistic of the ORT and PyTorch peers; bench/README.md).
add_executable(engine_calls engine_calls.cpp)
target_link_libraries(engine_calls PRIVATE deixis::engine deixis::weights deixis_warnings)

# Devices: report decoding, orientation update, TrackingFrame, capture replay (devices/README.md, "Performance").
if(TARGET deixis_devices)
  add_executable(bench_devices bench_devices.cpp)
  target_link_libraries(bench_devices PRIVATE benchmark::benchmark deixis_devices deixis_warnings)
  target_compile_definitions(bench_devices PRIVATE DEIXIS_SHARED_DIR="${DEIXIS_SHARED_DIR}")
endif()

# IK: one FABRIK / CCD solve on four workloads (bench/README.md, "## IK").
add_executable(bench_ik bench_ik.cpp)
target_link_libraries(bench_ik PRIVATE benchmark::benchmark deixis::ik deixis::engine deixis::weights deixis_warnings)

# ONNX Runtime peer for the engine comparison: optional (bench/ort/CMakeLists.txt).
add_subdirectory(ort)

# Scene: target inference per frame, room changes, room file parse (bench/README.md, "## Scene").
if(TARGET deixis_scene)
  add_executable(bench_scene bench_scene.cpp)
  target_link_libraries(bench_scene PRIVATE benchmark::benchmark deixis::scene deixis_warnings)
  target_include_directories(bench_scene PRIVATE ${PROJECT_SOURCE_DIR})
endif()

# Pipeline: one Avatar frame (resampling, network, IK) beside the bare Retargeter frame (bench/README.md, "## Pipeline").
if(TARGET deixis_pipeline)
  add_executable(bench_pipeline bench_pipeline.cpp)
  target_link_libraries(bench_pipeline PRIVATE benchmark::benchmark deixis::pipeline deixis::engine deixis::weights
                        deixis_warnings)
  target_include_directories(bench_pipeline PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(bench_pipeline PRIVATE DEIXIS_DEMO_SESSION="${PROJECT_SOURCE_DIR}/examples/demo-session.csv")
endif()

# CLI: the session CSV read and the output CSV written, row by row (bench/README.md, "## CLI session CSV").
add_executable(bench_cli_csv bench_cli_csv.cpp)
target_link_libraries(bench_cli_csv PRIVATE benchmark::benchmark deixis::engine deixis_warnings)
target_include_directories(bench_cli_csv PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(bench_cli_csv PRIVATE DEIXIS_DEMO_SESSION="${PROJECT_SOURCE_DIR}/examples/demo-session.csv")
