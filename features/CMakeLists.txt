deixis_header_module(features DEPS Eigen3::Eigen)
