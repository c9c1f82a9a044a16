# rockex_natnet: OptiTrack NatNet frame-of-data parsing/encoding, the
# mocap-to-world calibration and small POSIX UDP sockets. No DDS, no logging.
# (tests/unit/natnet compiles version.cc frame.cc frame_parser.cc
# frame_encoder.cc a second time with ASan+UBSan for the fuzz targets.)
rockex_library(NAME rockex_natnet
  SOURCES version.cc frame.cc frame_parser.cc frame_encoder.cc command.cc command_channel.cc
          calibration.cc calibration_fit.cc rigid_body_pose.cc udp_sender.cc udp_receiver.cc
  DEPS Eigen3::Eigen rockex_util)
