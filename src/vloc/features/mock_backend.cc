#include "vloc/features/mock_backend.h"

#include <utility>

namespace vloc {

Tensor::Tensor(std::vector<int64_t> tensor_shape) : shape(std::move(tensor_shape)) {
  int64_t n = 1;
  for (const int64_t d : shape) n *= d;
  data.assign(static_cast<size_t>(n), 0.0F);
}

float& Tensor::at(int64_t n, int64_t c, int64_t y, int64_t x) {
  VLOC_CHECK(shape.size() == 4) << "Tensor::at needs a 4-D tensor";
  return data[static_cast<size_t>(((n * shape[1] + c) * shape[2] + y) * shape[3] + x)];
}

MockBackend::MockBackend(std::vector<std::string> output_names, Compute compute)
    : output_names_(std::move(output_names)), compute_(std::move(compute)) {}

Status MockBackend::Run(const float* input, const std::vector<int64_t>& shape,
                        std::vector<TensorView>* outputs) {
  ++num_runs_;
  last_input_ = Tensor(shape);
  std::copy(input, input + last_input_.data.size(), last_input_.data.begin());
  TensorView input_view{last_input_.data.data(), shape};
  results_.assign(output_names_.size(), Tensor());
  VLOC_RETURN_IF_ERROR(compute_(input_view, &results_));
  outputs->resize(results_.size());
  for (size_t i = 0; i < results_.size(); ++i) {
    (*outputs)[i].data = results_[i].data.data();
    (*outputs)[i].shape = results_[i].shape;
  }
  return Status::Ok();
}

}  // namespace vloc
