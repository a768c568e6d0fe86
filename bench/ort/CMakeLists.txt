# The ONNX Runtime peer (bench/README.md, "ONNX Runtime"): optional. Built only
# when ORT's C API headers (the reference material, ${DEIXIS_SHARED_DIR}/peers,
# read at build time and never copied) and the CPU library (from npm:
# `npm ci --ignore-scripts` in this folder, pinned by package-lock.json) are
# both present; otherwise skipped with a message, as in a CI without npm.
set(DEIXIS_ORT_INCLUDE_DIR "${DEIXIS_SHARED_DIR}/peers/onnxruntime/include" CACHE PATH
    "ONNX Runtime C API headers (benchmark peer only)")
set(DEIXIS_ORT_LIBRARY
    "${CMAKE_CURRENT_SOURCE_DIR}/node_modules/onnxruntime-node/bin/napi-v6/linux/x64/libonnxruntime.so.1"
    CACHE FILEPATH "ONNX Runtime CPU library (benchmark peer only)")
if(EXISTS "${DEIXIS_ORT_INCLUDE_DIR}/onnxruntime_c_api.h" AND EXISTS "${DEIXIS_ORT_LIBRARY}")
  add_executable(ort_window_forward ort_window_forward.cpp)
  # SYSTEM: ORT's own header is not held to the project's warnings.
  target_include_directories(ort_window_forward SYSTEM PRIVATE "${DEIXIS_ORT_INCLUDE_DIR}")
  get_filename_component(ort_dir "${DEIXIS_ORT_LIBRARY}" DIRECTORY)
  target_link_libraries(ort_window_forward PRIVATE "${DEIXIS_ORT_LIBRARY}" deixis::io nlohmann_json::nlohmann_json
                        deixis_warnings)
  set_target_properties(ort_window_forward PROPERTIES BUILD_RPATH "${ort_dir}")
  message(STATUS "ort_window_forward: ONNX Runtime from ${DEIXIS_ORT_LIBRARY}")
else()
  message(STATUS "ort_window_forward: skipped (no ${DEIXIS_ORT_INCLUDE_DIR}/onnxruntime_c_api.h "
                 "or no ${DEIXIS_ORT_LIBRARY}; run `npm ci --ignore-scripts` in bench/ort)")
endif()
