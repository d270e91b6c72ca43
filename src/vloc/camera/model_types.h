#pragma once

// Shared helpers for the templated camera models.

#include <Eigen/Core>

namespace vloc {
namespace camera_internal {
template <typename X>
struct NonDeducedImpl {
  using type = X;
};
}  // namespace camera_internal

// Keeps an argument out of template deduction so that optional Jacobian pointers can be passed as
// a plain `nullptr`: the scalar T is deduced from the params and the point alone.
template <typename X>
using NonDeduced = typename camera_internal::NonDeducedImpl<X>::type;

}  // namespace vloc
