#include "dds/listener.h"

#include <spdlog/spdlog.h>

#include <utility>

#include "dds/error.h"

namespace rockex::dds {

DataListener::DataListener(dds_entity_t entity, std::function<void()> on_data)
    : entity_(entity), on_data_(std::make_unique<std::function<void()>>(std::move(on_data))) {
  listener_ = dds_create_listener(on_data_.get());
  dds_lset_data_available(listener_, &DataListener::OnDataAvailable);
  const dds_return_t rc = dds_set_listener(entity_, listener_);
  if (rc < 0) {
    dds_delete_listener(listener_);
    listener_ = nullptr;
    Check(rc, "set listener");
  }
}

DataListener::DataListener(DataListener&& other) noexcept
    : entity_(std::exchange(other.entity_, 0)),
      listener_(std::exchange(other.listener_, nullptr)),
      on_data_(std::move(other.on_data_)) {}

DataListener& DataListener::operator=(DataListener&& other) noexcept {
  if (this != &other) {
    Reset();
    entity_ = std::exchange(other.entity_, 0);
    listener_ = std::exchange(other.listener_, nullptr);
    on_data_ = std::move(other.on_data_);
  }
  return *this;
}

void DataListener::Reset() {
  if (listener_ == nullptr) return;
  // Cyclone returns from dds_set_listener once no callback of the old
  // listener is running, so on_data_ can go after it.
  const dds_return_t rc = dds_set_listener(entity_, nullptr);
  if (rc < 0 && rc != DDS_RETCODE_BAD_PARAMETER && rc != DDS_RETCODE_ALREADY_DELETED) {
    spdlog::warn("detaching the listener of entity {} failed: {}", entity_, dds_strretcode(rc));
  }
  dds_delete_listener(listener_);
  listener_ = nullptr;
  on_data_.reset();
  entity_ = 0;
}

void DataListener::OnDataAvailable(dds_entity_t, void* arg) { (*static_cast<std::function<void()>*>(arg))(); }

}  // namespace rockex::dds
