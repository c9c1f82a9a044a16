// A read-only memory mapping of a whole file, so readers hand out views of
// message data without copying.
#pragma once

#include <cstdint>
#include <span>
#include <string>

namespace rockex::recording {

class MappedFile {
 public:
  // Throws McapError when the file cannot be opened or mapped.
  explicit MappedFile(const std::string& path);
  ~MappedFile();
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  MappedFile(MappedFile&& other) noexcept;
  MappedFile& operator=(MappedFile&&) = delete;

  std::span<const uint8_t> bytes() const { return {data_, size_}; }

 private:
  const uint8_t* data_ = nullptr;
  size_t size_ = 0;
};

}  // namespace rockex::recording
