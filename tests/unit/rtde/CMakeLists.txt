# Unit tests of the RTDE wire format (rockex_rtde): no sockets.
rockex_test(NAME rtde_protocol_test SOURCES protocol_test.cc DEPS rockex_rtde)
