// Helpers for the recording tests: a scratch directory and file bytes.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace rockex::recording::testing {

// A fresh directory under the system temp dir, removed on destruction.
class ScratchDir {
 public:
  // Prefers $TMPDIR, then /dev/shm (the per-byte truncation test writes
  // thousands of small files; tmpfs makes that 10x faster than the disk).
  ScratchDir() {
    std::filesystem::path base = std::filesystem::temp_directory_path();
    if (std::getenv("TMPDIR") == nullptr && ::access("/dev/shm", W_OK) == 0) base = "/dev/shm";
    std::string tmpl = (base / "rockex_mcap_XXXXXX").string();
    path_ = ::mkdtemp(tmpl.data());
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string File(const std::string& name) const { return path_ + "/" + name; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

inline std::vector<uint8_t> ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

inline void WriteBytes(const std::string& path, const std::vector<uint8_t>& bytes, size_t n) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(n));
}

// Deterministic payload of `size` bytes for message k (CDR-like header first).
inline std::vector<uint8_t> Payload(uint64_t k, size_t size) {
  std::vector<uint8_t> p(size);
  for (size_t i = 0; i < size; ++i) p[i] = static_cast<uint8_t>((k * 131 + i * 7 + 3) & 0xFF);
  if (size >= 4) {
    p[0] = 0;
    p[1] = 1;
    p[2] = 0;
    p[3] = 0;
  }
  return p;
}

}  // namespace rockex::recording::testing
