deixis_header_module(ik DEPS deixis::features)
