deixis_header_module(weights DEPS deixis::engine nlohmann_json::nlohmann_json)
