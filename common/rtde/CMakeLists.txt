# rockex_rtde: a Universal Robots RTDE client (protocol version 2, TCP port
# 30004): the wire format (protocol.h) and a blocking client (client.h). No
# DDS, no logging; written from UR's published RTDE guide.
rockex_library(NAME rockex_rtde
  SOURCES protocol.cc client.cc
  DEPS rockex_util)
