// Move-only owner of a dds_entity_t: the destructor deletes it (and so its
// children), logs a failure and never throws.
#pragma once

#include <dds/dds.h>

#include <utility>

namespace rockex::dds {

class Entity {
 public:
  Entity() = default;
  explicit Entity(dds_entity_t handle) : handle_(handle) {}
  ~Entity() { Reset(); }
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;
  Entity(Entity&& other) noexcept : handle_(std::exchange(other.handle_, 0)) {}
  Entity& operator=(Entity&& other) noexcept {
    if (this != &other) {
      Reset();
      handle_ = std::exchange(other.handle_, 0);
    }
    return *this;
  }
  dds_entity_t get() const { return handle_; }
  explicit operator bool() const { return handle_ > 0; }
  void Reset();
  dds_entity_t Release() { return std::exchange(handle_, 0); }

 private:
  dds_entity_t handle_ = 0;
};

}  // namespace rockex::dds
