# tests for service/ (issue 11): the link, the daemon's parts, and deixisd end to end on loopback.
deixis_add_test(service_link_test SOURCES link_test.cpp LIBS deixis::link)
