#include "vloc/features/model_adapter.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace vloc {
namespace {

constexpr int kCell = 8;
constexpr int kCellChannels = kCell * kCell + 1;  // 64 positions + "no keypoint"

const std::vector<ModelSpec>& Specs() {
  static const std::vector<ModelSpec> kSpecs = {
      {LearnedModel::kXFeat, "xfeat.onnx", ColorInput::kGray, 32, {"semi", "desc", "reliability"},
       0.0F},
      {LearnedModel::kSuperPoint, "superpoint.onnx", ColorInput::kGray, 8, {"semi", "desc"},
       0.005F},
      {LearnedModel::kAlikeT, "alike_t.onnx", ColorInput::kRgb, 32, {"score", "descriptor"}, 0.05F},
      {LearnedModel::kDisk, "disk.onnx", ColorInput::kRgb, 16, {"score", "descriptor_raw"}, 0.0F},
      {LearnedModel::kD2Net, "d2net.onnx", ColorInput::kRgb, 8, {"dense_features"}, 0.0F},
  };
  return kSpecs;
}

std::string ShapeString(const TensorView& v) {
  std::string s = "[";
  for (size_t i = 0; i < v.shape.size(); ++i) s += (i ? "x" : "") + std::to_string(v.shape[i]);
  return s + "]";
}

// Checks a N=1 CHW output of `channels` (0 = any) x rows x cols; returns its channel count.
Result<int> CheckChw(const ModelSpec& spec, size_t index, const TensorView& v, int channels,
                     int rows, int cols) {
  const bool ok = v.data != nullptr && v.shape.size() == 4 && v.shape[0] == 1 &&
                  (channels == 0 || v.shape[1] == channels) && v.shape[2] == rows &&
                  v.shape[3] == cols;
  if (!ok) {
    return DataLoss(spec.file_name + ": output '" + spec.output_names[index] + "' has shape " +
                    ShapeString(v) + ", expected [1x" +
                    (channels ? std::to_string(channels) : std::string("D")) + "x" +
                    std::to_string(rows) + "x" + std::to_string(cols) + "]");
  }
  return static_cast<int>(v.shape[1]);
}

void NormalizeCells(DescriptorMap* map) {
  const size_t cells = static_cast<size_t>(map->rows) * map->cols;
  for (size_t i = 0; i < cells; ++i) {
    float* d = map->data.data() + i * map->dim;
    float norm2 = 0.0F;
    for (int k = 0; k < map->dim; ++k) norm2 += d[k] * d[k];
    if (norm2 <= 0.0F) continue;
    const float inv = 1.0F / std::sqrt(norm2);
    for (int k = 0; k < map->dim; ++k) d[k] *= inv;
  }
}

Status DecodeCellModel(const ModelSpec& spec, const std::vector<TensorView>& outputs, int height,
                       int width, UnifiedOutput* out) {
  const int rows = height / kCell;
  const int cols = width / kCell;
  VLOC_RETURN_IF_ERROR(CheckChw(spec, 0, outputs[0], kCellChannels, rows, cols).status());
  VLOC_ASSIGN_OR_RETURN(const int dim, CheckChw(spec, 1, outputs[1], 0, rows, cols));
  UnfoldCellLogits(outputs[0].data, rows, cols, &out->score_map, &out->work_a);
  if (spec.model == LearnedModel::kXFeat) {
    VLOC_RETURN_IF_ERROR(CheckChw(spec, 2, outputs[2], 1, rows, cols).status());
    const cv::Mat reliability(rows, cols, CV_32F, const_cast<float*>(outputs[2].data));
    cv::resize(reliability, out->work_b, out->score_map.size(), 0, 0, cv::INTER_LINEAR);
    cv::multiply(out->score_map, out->work_b, out->score_map);
  }
  TransposeToCells(outputs[1].data, dim, rows, cols, kCell, &out->descriptors);
  // XFeat and SuperPoint L2-normalise the dense map before interpolating it.
  NormalizeCells(&out->descriptors);
  return Status::Ok();
}

Status DecodeDenseModel(const ModelSpec& spec, const std::vector<TensorView>& outputs, int height,
                        int width, DescriptorGrid grid, UnifiedOutput* out) {
  VLOC_RETURN_IF_ERROR(CheckChw(spec, 0, outputs[0], 1, height, width).status());
  VLOC_ASSIGN_OR_RETURN(const int dim, CheckChw(spec, 1, outputs[1], 0, height, width));
  cv::Mat(height, width, CV_32F, const_cast<float*>(outputs[0].data)).copyTo(out->score_map);
  if (grid == DescriptorGrid::kNative) {
    TransposeToCells(outputs[1].data, dim, height, width, 1, &out->descriptors);
  } else {
    PoolToCells(outputs[1].data, dim, height, width, kCell, &out->descriptors);
  }
  return Status::Ok();
}

// D2-Net soft detection (Dusmanu et al. 2019, Eq. 3-5) on ReLU'd dense features.
void D2NetScore(const float* features, int dim, int rows, int cols, cv::Mat* score,
                cv::Mat* work) {
  const size_t plane = static_cast<size_t>(rows) * cols;
  float global_max = 0.0F;
  for (size_t i = 0; i < plane * dim; ++i) global_max = std::max(global_max, features[i]);
  const float inv_max = global_max > 0.0F ? 1.0F / global_max : 0.0F;
  score->create(rows, cols, CV_32F);
  score->setTo(0.0F);
  work->create(rows, cols, CV_32F);  // channel maximum per pixel
  float* depth_max = work->ptr<float>();
  std::fill(depth_max, depth_max + plane, 0.0F);
  for (int k = 0; k < dim; ++k) {
    const float* f = features + k * plane;
    for (size_t i = 0; i < plane; ++i) depth_max[i] = std::max(depth_max[i], std::max(f[i], 0.F));
  }
  cv::Mat exp_map(rows + 2, cols + 2, CV_32F);
  cv::Mat box_sum;
  for (int k = 0; k < dim; ++k) {
    const float* f = features + k * plane;
    exp_map.setTo(1.0F);  // D2-Net pads exp() with 1
    for (int r = 0; r < rows; ++r) {
      float* e = exp_map.ptr<float>(r + 1) + 1;
      for (int c = 0; c < cols; ++c) e[c] = std::exp(std::max(f[r * cols + c], 0.0F) * inv_max);
    }
    cv::boxFilter(exp_map, box_sum, CV_32F, cv::Size(3, 3), cv::Point(-1, -1), false,
                  cv::BORDER_CONSTANT);
    for (int r = 0; r < rows; ++r) {
      const float* e = exp_map.ptr<float>(r + 1) + 1;
      const float* s = box_sum.ptr<float>(r + 1) + 1;
      float* out = score->ptr<float>(r);
      for (int c = 0; c < cols; ++c) {
        const float dm = depth_max[r * cols + c];
        if (dm <= 0.0F) continue;
        const float v = (e[c] / s[c]) * (std::max(f[r * cols + c], 0.0F) / dm);
        out[c] = std::max(out[c], v);
      }
    }
  }
  const double total = cv::sum(*score)[0];
  if (total > 0.0) *score *= 1.0 / total;
}

Status DecodeD2Net(const ModelSpec& spec, const std::vector<TensorView>& outputs, int height,
                   int width, DescriptorGrid grid, UnifiedOutput* out) {
  const TensorView& v = outputs[0];
  if (v.shape.size() != 4 || v.shape[0] != 1 || v.shape[2] <= 0 || v.shape[3] <= 0 ||
      height % v.shape[2] != 0 || width % v.shape[3] != 0 ||
      height / v.shape[2] != width / v.shape[3] || kCell % (height / v.shape[2]) != 0) {
    return DataLoss(spec.file_name + ": output '" + spec.output_names[0] + "' has shape " +
                    ShapeString(v) + ", expected [1xDx(H/s)x(W/s)] with s in {1,2,4,8} for an " +
                    std::to_string(width) + "x" + std::to_string(height) + " input");
  }
  const int dim = static_cast<int>(v.shape[1]);
  const int rows = static_cast<int>(v.shape[2]);
  const int cols = static_cast<int>(v.shape[3]);
  const int stride = height / rows;
  cv::Mat coarse;
  D2NetScore(v.data, dim, rows, cols, &coarse, &out->work_a);
  if (stride == 1) {
    coarse.copyTo(out->score_map);
  } else {
    cv::resize(coarse, out->score_map, cv::Size(width, height), 0, 0, cv::INTER_LINEAR);
  }
  // Descriptors after the ReLU, as D2-Net uses them.
  out->work_b.create(1, static_cast<int>(v.num_elements()), CV_32F);
  float* relu = out->work_b.ptr<float>();
  for (int64_t i = 0; i < v.num_elements(); ++i) relu[i] = std::max(v.data[i], 0.0F);
  if (grid == DescriptorGrid::kNative || stride == kCell) {
    TransposeToCells(relu, dim, rows, cols, stride, &out->descriptors);
  } else {
    PoolToCells(relu, dim, rows, cols, kCell / stride, &out->descriptors);
    out->descriptors.stride = kCell;
  }
  return Status::Ok();
}

}  // namespace

const char* LearnedModelName(LearnedModel model) {
  switch (model) {
    case LearnedModel::kXFeat:
      return "xfeat";
    case LearnedModel::kSuperPoint:
      return "superpoint";
    case LearnedModel::kAlikeT:
      return "alike_t";
    case LearnedModel::kDisk:
      return "disk";
    case LearnedModel::kD2Net:
      return "d2net";
  }
  return "unknown";
}

Result<LearnedModel> ParseLearnedModel(const std::string& name) {
  for (const LearnedModel model : AllLearnedModels()) {
    if (name == LearnedModelName(model)) return model;
  }
  if (name == "alike" || name == "alike-t") return LearnedModel::kAlikeT;
  if (name == "d2-net") return LearnedModel::kD2Net;
  return InvalidArgument("unknown learned model '" + name +
                         "' (expected xfeat, superpoint, alike_t, disk or d2net)");
}

const std::vector<LearnedModel>& AllLearnedModels() {
  static const std::vector<LearnedModel> kModels = {LearnedModel::kXFeat, LearnedModel::kSuperPoint,
                                                    LearnedModel::kAlikeT, LearnedModel::kDisk,
                                                    LearnedModel::kD2Net};
  return kModels;
}

const ModelSpec& GetModelSpec(LearnedModel model) {
  for (const ModelSpec& spec : Specs()) {
    if (spec.model == model) return spec;
  }
  VLOC_CHECK(false) << "no spec for model " << static_cast<int>(model);
  return Specs().front();
}

void UnfoldCellLogits(const float* semi, int rows, int cols, cv::Mat* score, cv::Mat* work) {
  const int cells = rows * cols;
  const cv::Mat logits(kCellChannels, cells, CV_32F, const_cast<float*>(semi));
  // Softmax over the 65 channels of each cell, vectorised along the cells.
  cv::Mat max_row;
  cv::reduce(logits, max_row, 0, cv::REDUCE_MAX);
  work->create(kCellChannels, cells, CV_32F);
  for (int k = 0; k < kCellChannels; ++k) cv::subtract(logits.row(k), max_row, work->row(k));
  cv::exp(*work, *work);
  cv::Mat sum_row;
  cv::reduce(*work, sum_row, 0, cv::REDUCE_SUM);
  const float* sum = sum_row.ptr<float>();
  score->create(rows * kCell, cols * kCell, CV_32F);
  for (int k = 0; k < kCell * kCell; ++k) {
    const float* e = work->ptr<float>(k);
    const int dy = k / kCell;
    const int dx = k % kCell;
    for (int r = 0; r < rows; ++r) {
      float* out = score->ptr<float>(r * kCell + dy) + dx;
      const float* er = e + r * cols;
      const float* sr = sum + r * cols;
      for (int c = 0; c < cols; ++c) out[c * kCell] = er[c] / sr[c];
    }
  }
}

void TransposeToCells(const float* chw, int dim, int height, int width, int stride,
                      DescriptorMap* map) {
  map->rows = height;
  map->cols = width;
  map->dim = dim;
  map->stride = stride;
  const int plane = height * width;
  map->data.resize(static_cast<size_t>(plane) * dim);
  // (dim x plane) -> (plane x dim); OpenCV's transpose is cache-blocked.
  const cv::Mat in(dim, plane, CV_32F, const_cast<float*>(chw));
  cv::Mat out(plane, dim, CV_32F, map->data.data());
  cv::transpose(in, out);
}

void PoolToCells(const float* chw, int dim, int height, int width, int factor,
                 DescriptorMap* map) {
  VLOC_CHECK(factor > 0 && height % factor == 0 && width % factor == 0)
      << "PoolToCells: " << width << "x" << height << " is not a multiple of " << factor;
  map->rows = height / factor;
  map->cols = width / factor;
  map->dim = dim;
  map->stride = factor;
  map->data.resize(static_cast<size_t>(map->rows) * map->cols * dim);
  const float scale = 1.0F / static_cast<float>(factor * factor);
  std::vector<float> acc(map->cols);
  const size_t plane = static_cast<size_t>(height) * width;
  for (int d = 0; d < dim; ++d) {
    for (int rb = 0; rb < map->rows; ++rb) {
      std::fill(acc.begin(), acc.end(), 0.0F);
      for (int yy = 0; yy < factor; ++yy) {
        const float* row = chw + d * plane + static_cast<size_t>(rb * factor + yy) * width;
        for (int cb = 0; cb < map->cols; ++cb) {
          float s = 0.0F;
          for (int xx = 0; xx < factor; ++xx) s += row[cb * factor + xx];
          acc[cb] += s;
        }
      }
      float* out = map->data.data() + static_cast<size_t>(rb) * map->cols * dim + d;
      for (int cb = 0; cb < map->cols; ++cb) out[static_cast<size_t>(cb) * dim] = acc[cb] * scale;
    }
  }
}

Status DecodeOutputs(const ModelSpec& spec, const std::vector<TensorView>& outputs, int height,
                     int width, DescriptorGrid grid, UnifiedOutput* unified) {
  if (outputs.size() != spec.output_names.size()) {
    return DataLoss(spec.file_name + ": expected " + std::to_string(spec.output_names.size()) +
                    " outputs, got " + std::to_string(outputs.size()));
  }
  if (height <= 0 || width <= 0 || height % spec.size_multiple != 0 ||
      width % spec.size_multiple != 0) {
    return InvalidArgument(spec.file_name + ": input " + std::to_string(width) + "x" +
                           std::to_string(height) + " is not a multiple of " +
                           std::to_string(spec.size_multiple));
  }
  switch (spec.model) {
    case LearnedModel::kXFeat:
    case LearnedModel::kSuperPoint:
      return DecodeCellModel(spec, outputs, height, width, unified);
    case LearnedModel::kAlikeT:
    case LearnedModel::kDisk:
      return DecodeDenseModel(spec, outputs, height, width, grid, unified);
    case LearnedModel::kD2Net:
      return DecodeD2Net(spec, outputs, height, width, grid, unified);
  }
  return Internal("unhandled model");
}

}  // namespace vloc
