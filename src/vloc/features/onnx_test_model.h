#pragma once

// Test support: writes tiny ONNX models by hand (a minimal protobuf encoder), so the backends and
// the D2-Net adapter are tested without shipping or downloading weights. Nothing is committed.

#include <string>
#include <vector>

namespace vloc::testing {

// A "D2-Net-like" network with D2-Net's I/O signature: input `input` 1x3xHxW (dynamic H, W),
// output `dense_features` 1 x dim x H/stride x W/stride = ReLU(Conv(input, kernel = stride,
// stride = stride)) with deterministic pseudo-random weights from `seed`.
std::string TinyD2NetModelBytes(int dim, int stride, unsigned seed);

// The conv weights used by TinyD2NetModelBytes (dim x 3 x stride x stride, then dim biases).
std::vector<float> TinyD2NetWeights(int dim, int stride, unsigned seed);

}  // namespace vloc::testing
