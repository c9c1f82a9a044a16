// DDS errors as exceptions carrying dds_strretcode text, and the checks that
// turn negative Cyclone return codes into them.
#pragma once

#include <dds/dds.h>

#include <stdexcept>
#include <string>
#include <string_view>

#include "util/cli.h"

namespace rockex::dds {

class DdsError : public std::runtime_error {
 public:
  DdsError(std::string_view what, dds_return_t code);
  dds_return_t code() const { return code_; }

 private:
  dds_return_t code_;
};

// A Cyclone configuration that cannot be used (malformed XML, unknown
// element, bad file URI). Services report it as a usage error (exit code 2).
class ConfigError : public DdsError, public util::UsageErrorTag {
 public:
  using DdsError::DdsError;
};

// Throws DdsError("<what>: <dds_strretcode>") when rc < 0; returns rc.
dds_return_t Check(dds_return_t rc, std::string_view what);

}  // namespace rockex::dds
