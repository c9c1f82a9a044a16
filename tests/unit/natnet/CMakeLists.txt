# Unit tests of rockex_natnet and of the mocap bridge core (rockex_mocap_core),
# plus the NatNet parser fuzz targets.
rockex_test(NAME natnet_version_test SOURCES version_test.cc DEPS rockex_natnet)
rockex_test(NAME natnet_frame_parser_test SOURCES frame_parser_test.cc DEPS rockex_natnet)
rockex_test(NAME natnet_frame_encoder_test SOURCES frame_encoder_test.cc DEPS rockex_natnet)
rockex_test(NAME natnet_frame_robustness_test SOURCES frame_robustness_test.cc DEPS rockex_natnet)
rockex_test(NAME natnet_calibration_test SOURCES calibration_test.cc DEPS rockex_natnet)
rockex_test(NAME natnet_calibration_fit_test SOURCES calibration_fit_test.cc DEPS rockex_natnet)
rockex_test(NAME natnet_udp_test SOURCES udp_test.cc DEPS rockex_natnet)
rockex_test(NAME mocap_bridge_core_test SOURCES bridge_core_test.cc DEPS rockex_mocap_core)
rockex_test(NAME natnet_command_test SOURCES command_test.cc DEPS rockex_mocap_core)

# The codec sources compiled again, with ASan+UBSan, into the fuzz targets
# (the rockex_natnet archive itself is built without sanitizers).
set(_natnet_codec
  ${CMAKE_SOURCE_DIR}/common/natnet/version.cc
  ${CMAKE_SOURCE_DIR}/common/natnet/frame.cc
  ${CMAKE_SOURCE_DIR}/common/natnet/frame_parser.cc
  ${CMAKE_SOURCE_DIR}/common/natnet/frame_encoder.cc
  ${CMAKE_SOURCE_DIR}/common/natnet/command.cc)
set(_sanitize -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)

# Seeded mutation fuzzer: ctest label "fuzz", runs ROCKEX_FUZZ_SECONDS (default 60).
rockex_test(NAME natnet_frame_fuzz_test SOURCES frame_fuzz_test.cc ${_natnet_codec}
  LABELS fuzz TIMEOUT 600)
target_compile_options(natnet_frame_fuzz_test PRIVATE ${_sanitize})
target_link_options(natnet_frame_fuzz_test PRIVATE -fsanitize=address,undefined)

# libFuzzer binary (clang only, not built by default):
#   cmake --build <build> --target natnet_frame_libfuzzer
#   <build>/bin/natnet_frame_libfuzzer -max_total_time=60
find_program(ROCKEX_CLANGXX NAMES clang++ clang++-14)
if(ROCKEX_CLANGXX)
  set(_libfuzzer_bin ${CMAKE_BINARY_DIR}/bin/natnet_frame_libfuzzer)
  add_custom_command(OUTPUT ${_libfuzzer_bin}
    COMMAND ${ROCKEX_CLANGXX} -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all
            -I${CMAKE_SOURCE_DIR}/common -I${CMAKE_SOURCE_DIR}
            ${CMAKE_CURRENT_SOURCE_DIR}/natnet_frame_libfuzzer.cc ${_natnet_codec} -o ${_libfuzzer_bin}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/natnet_frame_libfuzzer.cc ${_natnet_codec}
    COMMENT "Building libFuzzer target natnet_frame_libfuzzer with clang"
    VERBATIM)
  add_custom_target(natnet_frame_libfuzzer DEPENDS ${_libfuzzer_bin})
endif()
