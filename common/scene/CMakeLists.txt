# rockex_scene: the derived 3-D scene of one rig (foxglove.SceneUpdate and
# foxglove.FrameTransform as JSON) from its DDS samples; no I/O, no network.
set(_schema_cc ${CMAKE_CURRENT_BINARY_DIR}/scene_schemas.cc)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/schemas/SceneUpdate.json _scene_json)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/schemas/FrameTransform.json _tf_json)
file(GENERATE OUTPUT ${_schema_cc} CONTENT
"// Generated from common/scene/schemas/*.json; do not edit.
#include \"scene/rig_scene.h\"
namespace rockex::scene {
const char* SceneUpdateJsonSchema() { return R\"rockexjson(${_scene_json})rockexjson\"; }
const char* FrameTransformJsonSchema() { return R\"rockexjson(${_tf_json})rockexjson\"; }
}  // namespace rockex::scene
")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/schemas/SceneUpdate.json ${CMAKE_CURRENT_SOURCE_DIR}/schemas/FrameTransform.json)
rockex_library(NAME rockex_scene SOURCES rig_scene.cc scene_stream.cc ${_schema_cc}
  DEPS rockex_rig_schema rockex_dds rockex_sim rockex_idl nlohmann_json::nlohmann_json)
