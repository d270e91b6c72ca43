#pragma once

// Little-endian byte writing and bounds-checked reading for the map file format. The reader never
// reads past its end: every Read returns false instead, and counts read from a file are checked
// against the bytes left before anything is allocated, so a corrupt count cannot exhaust memory.

#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>

namespace vloc::map_internal {

class ByteWriter {
 public:
  template <typename T>
  void Put(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    const size_t offset = bytes_.size();
    bytes_.resize(offset + sizeof(T));
    std::memcpy(&bytes_[offset], &value, sizeof(T));
  }
  void PutBytes(const void* data, size_t size) {
    bytes_.append(static_cast<const char*>(data), size);
  }
  void PutString(const std::string& text) {
    Put(static_cast<uint32_t>(text.size()));
    bytes_.append(text);
  }
  const std::string& bytes() const { return bytes_; }
  std::string& mutable_bytes() { return bytes_; }

 private:
  std::string bytes_;
};

class ByteReader {
 public:
  ByteReader(const char* data, size_t size) : data_(data), size_(size) {}

  size_t remaining() const { return size_ - offset_; }
  bool at_end() const { return offset_ == size_; }

  template <typename T>
  bool Get(T* value) {
    static_assert(std::is_trivially_copyable_v<T>);
    if (remaining() < sizeof(T)) return false;
    std::memcpy(value, data_ + offset_, sizeof(T));
    offset_ += sizeof(T);
    return true;
  }
  bool GetBytes(void* out, size_t size) {
    if (remaining() < size) return false;
    std::memcpy(out, data_ + offset_, size);
    offset_ += size;
    return true;
  }
  // A string of at most max_size bytes.
  bool GetString(std::string* text, size_t max_size = 1 << 20) {
    uint32_t size = 0;
    if (!Get(&size) || size > max_size || size > remaining()) return false;
    text->assign(data_ + offset_, size);
    offset_ += size;
    return true;
  }
  // True when `count` items of `item_bytes` each can still be in the buffer.
  bool CanHold(uint64_t count, size_t item_bytes) const {
    return item_bytes == 0 || count <= remaining() / item_bytes;
  }
  const char* cursor() const { return data_ + offset_; }
  bool Skip(size_t size) {
    if (remaining() < size) return false;
    offset_ += size;
    return true;
  }

 private:
  const char* data_;
  size_t size_;
  size_t offset_ = 0;
};

}  // namespace vloc::map_internal
