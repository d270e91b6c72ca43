#pragma once

// A scripted InferenceBackend for unit tests: a function computes the outputs from the input, so
// tests can place known peaks in score maps and check the geometry of every adapter. It has one
// input named "input" and float32 outputs; RunNamed keeps the base's kUnimplemented.

#include <functional>
#include <string>
#include <vector>

#include "vloc/features/inference_backend.h"

namespace vloc {

// An owned row-major float32 tensor.
struct Tensor {
  std::vector<int64_t> shape;
  std::vector<float> data;

  Tensor() = default;
  explicit Tensor(std::vector<int64_t> tensor_shape);
  // Element (n, c, y, x) of a 4-D tensor.
  float& at(int64_t n, int64_t c, int64_t y, int64_t x);
};

class MockBackend final : public InferenceBackend {
 public:
  // `compute(input_view, outputs)` fills one Tensor per name in `output_names`.
  using Compute = std::function<Status(const TensorView& input, std::vector<Tensor>* outputs)>;

  MockBackend(std::vector<std::string> output_names, Compute compute);

  BackendType type() const override { return BackendType::kMock; }
  const std::vector<std::string>& input_names() const override { return input_names_; }
  const std::vector<std::string>& output_names() const override { return output_names_; }
  Status Run(const float* input, const std::vector<int64_t>& shape,
             std::vector<TensorView>* outputs) override;

  int num_runs() const { return num_runs_; }
  // Copy of the last input, for tests of preprocessing.
  const Tensor& last_input() const { return last_input_; }

 private:
  std::vector<std::string> input_names_ = {"input"};
  std::vector<std::string> output_names_;
  Compute compute_;
  std::vector<Tensor> results_;
  Tensor last_input_;
  int num_runs_ = 0;
};

}  // namespace vloc
