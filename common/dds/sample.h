// Ownership of samples of idlc-generated C types: Owned<T> frees what
// Cyclone allocated inside (strings, sequences) when it goes away.
#pragma once

#include <dds/dds.h>

#include <cstring>
#include <type_traits>
#include <vector>

#include "dds/topic_traits.h"

namespace rockex::dds {

template <class T>
class Owned {
  static_assert(std::is_trivially_copyable_v<T>, "idlc C types are plain structs");

 public:
  Owned() { std::memset(&value_, 0, sizeof(T)); }
  // Takes over `raw` (its heap members); `raw` is zeroed.
  explicit Owned(T& raw) {
    std::memcpy(&value_, &raw, sizeof(T));
    std::memset(&raw, 0, sizeof(T));
  }
  ~Owned() { dds_sample_free(&value_, TopicTraits<T>::Descriptor(), DDS_FREE_CONTENTS); }
  Owned(const Owned&) = delete;
  Owned& operator=(const Owned&) = delete;
  Owned(Owned&& other) noexcept : Owned(other.value_) {}
  Owned& operator=(Owned&& other) noexcept {
    if (this != &other) {
      dds_sample_free(&value_, TopicTraits<T>::Descriptor(), DDS_FREE_CONTENTS);
      std::memcpy(&value_, &other.value_, sizeof(T));
      std::memset(&other.value_, 0, sizeof(T));
    }
    return *this;
  }
  T& operator*() { return value_; }
  const T& operator*() const { return value_; }
  T* operator->() { return &value_; }
  const T* operator->() const { return &value_; }

 private:
  T value_;
};

// Points a Cyclone sequence at caller-owned storage for writing (no copy;
// Cyclone will not free it). `storage` must outlive the write.
template <class Seq, class V>
void BorrowInto(Seq& seq, std::vector<V>& storage) {
  seq._buffer = storage.data();
  seq._length = static_cast<uint32_t>(storage.size());
  seq._maximum = static_cast<uint32_t>(storage.size());
  seq._release = false;
}

// Copies a bounded C string field (char[N]) from `s`, truncating; always terminated.
template <std::size_t N>
void CopyString(char (&dst)[N], const std::string& s) {
  const std::size_t n = s.size() < N - 1 ? s.size() : N - 1;
  std::memcpy(dst, s.data(), n);
  dst[n] = '\0';
}

}  // namespace rockex::dds
