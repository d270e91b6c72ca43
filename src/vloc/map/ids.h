#pragma once

// Typed identifiers of prior-map entities. They are stable across save and load and never
// vector indices that could shift.

#include <cstdint>
#include <functional>
#include <limits>

namespace vloc {

template <typename Tag>
struct TypedId {
  static constexpr uint32_t kInvalidValue = std::numeric_limits<uint32_t>::max();
  uint32_t value = kInvalidValue;

  constexpr TypedId() = default;
  constexpr explicit TypedId(uint32_t v) : value(v) {}
  constexpr bool valid() const { return value != kInvalidValue; }
  friend constexpr bool operator==(TypedId a, TypedId b) { return a.value == b.value; }
  friend constexpr bool operator!=(TypedId a, TypedId b) { return a.value != b.value; }
  friend constexpr bool operator<(TypedId a, TypedId b) { return a.value < b.value; }
};

struct MapKeyframeTag {};
struct MapPointTag {};
using MapKeyframeId = TypedId<MapKeyframeTag>;
using MapPointId = TypedId<MapPointTag>;

}  // namespace vloc

template <typename Tag>
struct std::hash<vloc::TypedId<Tag>> {
  size_t operator()(vloc::TypedId<Tag> id) const { return std::hash<uint32_t>()(id.value); }
};
