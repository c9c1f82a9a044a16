// The text of each idl/*.idl file, compiled in so recordings carry their schema.
#pragma once
#include <string_view>

namespace rockex::idl {
// `file` is the base name without extension ("rig", "estimation", "model",
// "rpc_status"; not the test-only rpc_test); returns an empty view for an
// unknown name.
std::string_view IdlFileText(std::string_view file);
}  // namespace rockex::idl
