# deixis::ik: header-only inverse kinematics (skeleton, FABRIK / CCD solvers, BVH).
# Only Eigen: the solver headers are self-contained. skeleton_json.hpp additionally
# needs nlohmann_json::nlohmann_json, linked by whoever includes it.
deixis_header_module(ik DEPS Eigen3::Eigen)
