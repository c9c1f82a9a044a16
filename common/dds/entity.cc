#include "dds/entity.h"

#include <spdlog/spdlog.h>

namespace rockex::dds {

void Entity::Reset() {
  if (handle_ > 0) {
    const dds_return_t rc = dds_delete(handle_);
    // Already deleted (e.g. as a child of a deleted participant) is fine.
    if (rc < 0 && rc != DDS_RETCODE_BAD_PARAMETER && rc != DDS_RETCODE_ALREADY_DELETED) {
      spdlog::warn("dds_delete({}) failed: {}", handle_, dds_strretcode(rc));
    }
  }
  handle_ = 0;
}

}  // namespace rockex::dds
