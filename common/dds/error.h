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
  // `what` in full, without the return code's text appended.
  DdsError(dds_return_t code, std::string_view what);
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

// A DDS Security problem of this process's own identity or permissions (a
// certificate expired, a document edited after signing, a topic its
// permissions do not cover in a partition): one line naming the file and
// the fix. A usage error (exit code 2), like ConfigError.
class SecurityError : public DdsError, public util::UsageErrorTag {
 public:
  explicit SecurityError(std::string_view what) : DdsError(DDS_RETCODE_NOT_ALLOWED_BY_SECURITY, what) {}
};

// The identity a secure participant of this process took and its
// permissions file, for the message of an entity its permissions do not
// allow (set by Participant).
void SetSecurityContext(const std::string& identity, const std::string& permissions_file);

// Throws DdsError("<what>: <dds_strretcode>") when rc < 0; returns rc.
// DDS_RETCODE_NOT_ALLOWED_BY_SECURITY throws SecurityError naming the
// identity, its permissions file and the fix.
dds_return_t Check(dds_return_t rc, std::string_view what);

}  // namespace rockex::dds
