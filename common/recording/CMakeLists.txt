# rockex_recording: MCAP writer, reader, validator and crash recovery (no DDS, no logging).
rockex_library(NAME rockex_recording
  SOURCES crc32.cc mapped_file.cc mcap_encoding.cc mcap_scan.cc mcap_writer.cc mcap_reader.cc
          mcap_recover.cc mcap_validate.cc recording_path.cc rotating_writer.cc stamp_text.cc
  DEPS rockex_util)
target_compile_definitions(rockex_recording PRIVATE ROCKEX_RECORDING_VERSION="${PROJECT_VERSION}")
