// Move-only owner of a DDS listener attached to one entity, like Entity for
// entities: `on_data` runs on Cyclone's receive thread for every
// data-available event until the owner detaches it (Reset or destructor:
// dds_set_listener(entity, nullptr), then dds_delete_listener; failures
// logged, never thrown). The entity must outlive the attachment.
#pragma once

#include <dds/dds.h>

#include <functional>
#include <memory>

namespace rockex::dds {

class DataListener {
 public:
  DataListener() = default;
  // Attaches at once. Throws DdsError when Cyclone refuses the listener.
  DataListener(dds_entity_t entity, std::function<void()> on_data);
  ~DataListener() { Reset(); }
  DataListener(const DataListener&) = delete;
  DataListener& operator=(const DataListener&) = delete;
  DataListener(DataListener&& other) noexcept;
  DataListener& operator=(DataListener&& other) noexcept;

  // Detaches and frees; a no-op when not attached.
  void Reset();
  explicit operator bool() const { return listener_ != nullptr; }

 private:
  static void OnDataAvailable(dds_entity_t, void* arg);

  dds_entity_t entity_ = 0;
  dds_listener_t* listener_ = nullptr;
  // On the heap: Cyclone holds its address, which a move must not change.
  std::unique_ptr<std::function<void()>> on_data_;
};

}  // namespace rockex::dds
