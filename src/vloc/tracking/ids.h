#pragma once

// Typed ids of the local ORB map's entities. Ids are assigned once, never reused, and are not
// indices into any container, so they stay valid when keyframes or points are removed.

#include <cstdint>
#include <functional>

namespace vloc::tracking {

template <typename Tag>
struct TypedId {
  int64_t value = -1;

  constexpr TypedId() = default;
  constexpr explicit TypedId(int64_t v) : value(v) {}
  constexpr bool valid() const { return value >= 0; }
  friend constexpr bool operator==(TypedId a, TypedId b) { return a.value == b.value; }
  friend constexpr bool operator!=(TypedId a, TypedId b) { return a.value != b.value; }
  friend constexpr bool operator<(TypedId a, TypedId b) { return a.value < b.value; }
};

using KeyframeId = TypedId<struct KeyframeIdTag>;
using PointId = TypedId<struct PointIdTag>;

struct TypedIdHash {
  template <typename Tag>
  size_t operator()(TypedId<Tag> id) const {
    return std::hash<int64_t>()(id.value);
  }
};

}  // namespace vloc::tracking
