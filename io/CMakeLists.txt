# deixis::io: the library's one file reader, one atomic file writer and its
# Status / Result error convention. Header-only, POSIX.
deixis_header_module(io)
