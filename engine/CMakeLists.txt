deixis_header_module(engine DEPS deixis::features)
