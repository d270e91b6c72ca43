#pragma once

// Adapters from each learned network's raw outputs to the paper's unified representation
// (Sec. III-B, Fig. "Unified keypoint extraction process"): for a network input of H x W pixels,
//   - a score map, H x W float, larger = more likely a keypoint;
//   - a descriptor map, H/8 x W/8 x D float (unnormalised), cell (r, c) centred at pixel
//     (8c + 3.5, 8r + 3.5) of the network input.
// Per model:
//   XFeat       semi 65 x H/8 x W/8 logits -> softmax over 65, drop the dustbin, channel k to pixel
//               (8c + k%8, 8r + k/8); times the reliability map (H/8, upsampled bilinearly with the
//               same cell-centre convention), as XFeat scores its keypoints. desc 64 x H/8 x W/8,
//               each cell L2-normalised (XFeat normalises the dense map before interpolating).
//   SuperPoint  the same 65-channel unfold, no reliability; desc 256 x H/8 x W/8, cells
//               L2-normalised as SuperPoint does.
//   ALIKE-T     score 1 x H x W as is; descriptor 64 x H x W averaged over 8 x 8 cells.
//   DISK        score 1 x H x W as is; descriptor 128 x H x W averaged over 8 x 8 cells.
//   D2-Net      dense features D x H/s x W/s (s in {1, 2, 4, 8}, read from the output shape):
//               D2-Net's soft detection score max_k alpha_k * beta_k (alpha: softmax over the 3x3
//               neighbourhood of channel k after dividing by the image maximum; beta: ratio to the
//               channel maximum at the pixel), upsampled bilinearly to H x W; the features averaged
//               to 8 x 8 cells are the descriptors.
// With DescriptorGrid::kNative the full-resolution descriptor maps are kept (stride 1) instead.

#include <opencv2/core.hpp>

#include <string>
#include <vector>

#include "vloc/features/inference_backend.h"
#include "vloc/util/status.h"

namespace vloc {

enum class LearnedModel { kXFeat, kSuperPoint, kAlikeT, kDisk, kD2Net };

const char* LearnedModelName(LearnedModel model);  // "xfeat", "superpoint", "alike_t", ...
Result<LearnedModel> ParseLearnedModel(const std::string& name);
const std::vector<LearnedModel>& AllLearnedModels();

enum class ColorInput { kGray, kRgb };

// Where the descriptors are sampled: the paper's 8 x 8 cell grid, or (for models whose descriptor
// output is full resolution) the native map.
enum class DescriptorGrid { kCell8, kNative };

struct ModelSpec {
  LearnedModel model = LearnedModel::kXFeat;
  std::string file_name;  // in the model folder, e.g. "xfeat.onnx"
  ColorInput color = ColorInput::kGray;
  int size_multiple = 8;  // network input height and width must be multiples of this
  // Outputs the adapter reads, in the order DecodeOutputs expects them.
  std::vector<std::string> output_names;
  float default_min_score = 0.0F;  // selection threshold on the unified score map
};

const ModelSpec& GetModelSpec(LearnedModel model);

// H/s x W/s x D descriptors, row-major with the D values of one cell contiguous. Cell (r, c) is
// centred at network-input pixel (stride * c + (stride - 1) / 2, stride * r + (stride - 1) / 2).
struct DescriptorMap {
  int rows = 0;
  int cols = 0;
  int dim = 0;
  int stride = 8;
  std::vector<float> data;

  const float* cell(int r, int c) const {
    return data.data() + (static_cast<size_t>(r) * cols + c) * dim;
  }
};

struct UnifiedOutput {
  cv::Mat score_map;  // CV_32F, network input height x width
  DescriptorMap descriptors;
  // Scratch buffers reused across calls (not part of the result).
  cv::Mat work_a;
  cv::Mat work_b;
};

// Decodes `outputs` (views in spec.output_names order) of a network run on an input of
// `height` x `width` pixels into `unified`, reusing its buffers. Failure: kDataLoss naming the
// output whose shape does not fit the model.
Status DecodeOutputs(const ModelSpec& spec, const std::vector<TensorView>& outputs, int height,
                     int width, DescriptorGrid grid, UnifiedOutput* unified);

// Building blocks, exposed for tests and benchmarks. `semi` is 65 x rows x cols (CHW); `score`
// becomes (8 rows) x (8 cols).
void UnfoldCellLogits(const float* semi, int rows, int cols, cv::Mat* score, cv::Mat* work);
// Copies a D x H x W (CHW) map into `map` (H x W x D) with the given stride.
void TransposeToCells(const float* chw, int dim, int height, int width, int stride,
                      DescriptorMap* map);
// Averages a D x H x W (CHW) map over factor x factor blocks into `map` (H/f x W/f x D).
void PoolToCells(const float* chw, int dim, int height, int width, int factor, DescriptorMap* map);

}  // namespace vloc
