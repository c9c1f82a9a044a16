# DDS types (idlc -> C), their IDL text for MCAP schemas, and file schemas (protobuf).
set(ROCKEX_IDL_FILES
  ${CMAKE_CURRENT_SOURCE_DIR}/rig.idl
  ${CMAKE_CURRENT_SOURCE_DIR}/estimation.idl
  ${CMAKE_CURRENT_SOURCE_DIR}/model.idl
  ${CMAKE_CURRENT_SOURCE_DIR}/rpc_status.idl)

idlc_generate(TARGET rockex_idl FILES ${ROCKEX_IDL_FILES} WARNINGS no-implicit-extensibility)
target_link_libraries(rockex_idl INTERFACE CycloneDDS::ddsc)

# Test-only types (EchoRequest/EchoReply: the rpc tests, `rockex bench-rpc`)
# in a target of their own, so that no service links them (dds/echo_types.h).
idlc_generate(TARGET rockex_idl_test FILES ${CMAKE_CURRENT_SOURCE_DIR}/rpc_test.idl
  WARNINGS no-implicit-extensibility)
target_link_libraries(rockex_idl_test INTERFACE CycloneDDS::ddsc)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/rpc_test.idl)

# The IDL text itself, compiled in, so a recording carries its own schema.
set(_idl_text_cc ${CMAKE_CURRENT_BINARY_DIR}/idl_text.cc)
set(_body "// Generated from idl/*.idl; do not edit.\n#include \"idl/idl_text.h\"\nnamespace rockex::idl {\n")
foreach(_f ${ROCKEX_IDL_FILES})
  file(READ ${_f} _txt)
  get_filename_component(_n ${_f} NAME_WE)
  string(APPEND _body "const char* const k_${_n}_idl = R\"rockexidl(${_txt})rockexidl\";\n")
endforeach()
string(APPEND _body "std::string_view IdlFileText(std::string_view file) {\n")
foreach(_f ${ROCKEX_IDL_FILES})
  get_filename_component(_n ${_f} NAME_WE)
  string(APPEND _body "  if (file == \"${_n}\") return k_${_n}_idl;\n")
endforeach()
string(APPEND _body "  return {};\n}\n}  // namespace rockex::idl\n")
file(GENERATE OUTPUT ${_idl_text_cc} CONTENT "${_body}")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${ROCKEX_IDL_FILES})
add_library(rockex_idl_text STATIC ${_idl_text_cc})
target_include_directories(rockex_idl_text PUBLIC ${CMAKE_SOURCE_DIR})

# File schemas (model artifact, ...): every idl/*.proto.
file(GLOB ROCKEX_PROTO_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.proto)
if(ROCKEX_PROTO_FILES)
  add_library(rockex_proto STATIC)
  protobuf_generate(TARGET rockex_proto LANGUAGE cpp PROTOS ${ROCKEX_PROTO_FILES}
    IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR} PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
  target_include_directories(rockex_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
  target_link_libraries(rockex_proto PUBLIC protobuf::libprotobuf)
  set_target_properties(rockex_proto PROPERTIES POSITION_INDEPENDENT_CODE ON)
endif()
