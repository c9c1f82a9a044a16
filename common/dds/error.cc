#include "dds/error.h"

#include <mutex>

namespace rockex::dds {
namespace {
std::mutex context_mutex;
std::string context_identity, context_permissions;
}  // namespace

DdsError::DdsError(std::string_view what, dds_return_t code)
    : std::runtime_error(std::string(what) + ": " + dds_strretcode(code)), code_(code) {}

DdsError::DdsError(dds_return_t code, std::string_view what) : std::runtime_error(std::string(what)), code_(code) {}

void SetSecurityContext(const std::string& identity, const std::string& permissions_file) {
  std::lock_guard lock(context_mutex);
  context_identity = identity;
  context_permissions = permissions_file;
}

dds_return_t Check(dds_return_t rc, std::string_view what) {
  if (rc == DDS_RETCODE_NOT_ALLOWED_BY_SECURITY) {
    std::lock_guard lock(context_mutex);
    throw SecurityError(std::string(what) + ": not allowed by DDS Security: the permissions of identity " +
                        (context_identity.empty() ? std::string("?") : context_identity) + " (" +
                        context_permissions +
                        ") do not cover it; fix: run the service with the --rig its identity is for, or use the "
                        "identity whose role this is (common/security/policy.h lists them)");
  }
  if (rc < 0) throw DdsError(what, rc);
  return rc;
}

}  // namespace rockex::dds
