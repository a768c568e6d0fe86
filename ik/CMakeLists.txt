# deixis::ik: header-only inverse kinematics (skeleton, FABRIK / CCD solvers, BVH).
# Eigen and deixis::features (the 6D rotation decoding of the network's outputs).
# skeleton_json.hpp additionally needs nlohmann_json::nlohmann_json, linked by
# whoever includes it.
deixis_header_module(ik DEPS Eigen3::Eigen deixis::features deixis::engine deixis::io)
if(DEIXIS_FUZZ_ENABLED)
  add_subdirectory(fuzz)
endif()
