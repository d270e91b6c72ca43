#include "vloc/map/global_descriptor.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <string>

#include "vloc/util/check.h"

namespace vloc {
namespace {

using RowMatrix = GlobalDescriptorMatrix;

// Local descriptors in the input space: float rows as they are, binary rows as ±1 per bit (bit b
// of byte c at column 8c + b, least significant bit first).
RowMatrix ToInputSpace(const cv::Mat& descriptors, DescriptorType type) {
  if (type == DescriptorType::kFloat) {
    VLOC_CHECK(descriptors.type() == CV_32FC1) << "float descriptors must be CV_32F";
    RowMatrix out(descriptors.rows, descriptors.cols);
    for (int r = 0; r < descriptors.rows; ++r) {
      const float* row = descriptors.ptr<float>(r);
      std::copy(row, row + descriptors.cols, out.row(r).data());
    }
    return out;
  }
  VLOC_CHECK(descriptors.type() == CV_8UC1) << "binary descriptors must be CV_8U";
  RowMatrix out(descriptors.rows, descriptors.cols * 8);
  for (int r = 0; r < descriptors.rows; ++r) {
    const uchar* row = descriptors.ptr<uchar>(r);
    float* dst = out.row(r).data();
    for (int c = 0; c < descriptors.cols; ++c) {
      for (int b = 0; b < 8; ++b) dst[c * 8 + b] = ((row[c] >> b) & 1) ? 1.0F : -1.0F;
    }
  }
  return out;
}

// Index of the nearest centroid of every row: argmin_k |c_k|² − 2 x·c_k.
std::vector<int> Assign(const RowMatrix& x, const RowMatrix& centroids,
                        std::vector<float>* squared_distance = nullptr) {
  const Eigen::VectorXf centroid_norms = centroids.rowwise().squaredNorm();
  std::vector<int> assignment(static_cast<size_t>(x.rows()));
  if (squared_distance != nullptr) squared_distance->resize(assignment.size());
  constexpr Eigen::Index kBlock = 4096;
  for (Eigen::Index start = 0; start < x.rows(); start += kBlock) {
    const Eigen::Index rows = std::min(kBlock, x.rows() - start);
    const Eigen::MatrixXf dots = x.middleRows(start, rows) * centroids.transpose();
    for (Eigen::Index r = 0; r < rows; ++r) {
      Eigen::Index best = 0;
      const float value = (centroid_norms.transpose() - 2.0F * dots.row(r)).minCoeff(&best);
      assignment[static_cast<size_t>(start + r)] = static_cast<int>(best);
      if (squared_distance != nullptr) {
        (*squared_distance)[static_cast<size_t>(start + r)] =
            std::max(0.0F, value + x.row(start + r).squaredNorm());
      }
    }
  }
  return assignment;
}

double Uniform(std::mt19937& rng) { return static_cast<double>(rng()) / 4294967296.0; }

// k-means++ seeding (Arthur and Vassilvitskii, 2007): each next centroid is drawn with
// probability proportional to the squared distance to the nearest one chosen so far.
RowMatrix SeedCentroids(const RowMatrix& x, int k, std::mt19937& rng) {
  RowMatrix centroids(k, x.cols());
  const Eigen::Index n = x.rows();
  centroids.row(0) = x.row(static_cast<Eigen::Index>(rng() % static_cast<uint32_t>(n)));
  Eigen::VectorXd nearest = (x.rowwise() - centroids.row(0)).rowwise().squaredNorm().cast<double>();
  for (int c = 1; c < k; ++c) {
    const double total = nearest.sum();
    Eigen::Index chosen = 0;
    if (total > 0) {
      double target = Uniform(rng) * total;
      for (chosen = 0; chosen < n - 1; ++chosen) {
        target -= nearest[chosen];
        if (target < 0) break;
      }
    } else {
      chosen = static_cast<Eigen::Index>(rng() % static_cast<uint32_t>(n));
    }
    centroids.row(c) = x.row(chosen);
    nearest =
        nearest.cwiseMin((x.rowwise() - centroids.row(c)).rowwise().squaredNorm().cast<double>());
  }
  return centroids;
}

// Lloyd's iterations; a cluster left empty takes the row farthest from its centroid.
RowMatrix KMeans(const RowMatrix& x, int k, int iterations, std::mt19937& rng) {
  RowMatrix centroids = SeedCentroids(x, k, rng);
  std::vector<int> previous;
  for (int iteration = 0; iteration < iterations; ++iteration) {
    std::vector<float> distance;
    const std::vector<int> assignment = Assign(x, centroids, &distance);
    if (assignment == previous) break;
    Eigen::MatrixXd sums = Eigen::MatrixXd::Zero(k, x.cols());
    std::vector<int> counts(static_cast<size_t>(k), 0);
    for (Eigen::Index r = 0; r < x.rows(); ++r) {
      const int c = assignment[static_cast<size_t>(r)];
      sums.row(c) += x.row(r).cast<double>();
      ++counts[static_cast<size_t>(c)];
    }
    for (int c = 0; c < k; ++c) {
      if (counts[static_cast<size_t>(c)] > 0) {
        centroids.row(c) = (sums.row(c) / counts[static_cast<size_t>(c)]).cast<float>();
        continue;
      }
      const auto farthest = std::max_element(distance.begin(), distance.end());
      centroids.row(c) = x.row(farthest - distance.begin());
      *farthest = 0.0F;
    }
    previous = assignment;
  }
  return centroids;
}

// The `count` nearest centroids of every row (row-major, rows x count), nearest first.
std::vector<int> NearestCentroids(const RowMatrix& x, const RowMatrix& centroids, int count) {
  const Eigen::VectorXf centroid_norms = centroids.rowwise().squaredNorm();
  const int k = static_cast<int>(centroids.rows());
  std::vector<int> nearest(static_cast<size_t>(x.rows()) * static_cast<size_t>(count));
  const Eigen::MatrixXf dots = x * centroids.transpose();
  std::vector<int> order(static_cast<size_t>(k));
  for (Eigen::Index r = 0; r < x.rows(); ++r) {
    const Eigen::RowVectorXf distance = centroid_norms.transpose() - 2.0F * dots.row(r);
    std::iota(order.begin(), order.end(), 0);
    std::partial_sort(order.begin(), order.begin() + count, order.end(),
                      [&distance](int a, int b) { return distance[a] < distance[b]; });
    std::copy(order.begin(), order.begin() + count,
              nearest.begin() + static_cast<std::ptrdiff_t>(r * count));
  }
  return nearest;
}

// Steps 2-4 of the header: residuals per cluster (each row to its `assignments` nearest
// centroids), intra-normalisation, signed square root, L2. Empty (size 0) when there are no rows.
Eigen::VectorXf Vlad(const GlobalDescriptorModel& model, const RowMatrix& x) {
  const RowMatrix& centroids = model.centroids;
  const int assignments = model.assignments;
  if (x.rows() == 0) return {};
  const Eigen::Index k = centroids.rows();
  const Eigen::Index d = centroids.cols();
  const int count = std::clamp(assignments, 1, static_cast<int>(k));
  const std::vector<int> nearest = NearestCentroids(x, centroids, count);
  RowMatrix residuals = RowMatrix::Zero(k, d);
  for (Eigen::Index r = 0; r < x.rows(); ++r) {
    for (int j = 0; j < count; ++j) {
      const int c = nearest[static_cast<size_t>(r * count + j)];
      const Eigen::RowVectorXf residual = x.row(r) - centroids.row(c);
      const float length = residual.norm();
      if (!model.normalize_residuals) {
        residuals.row(c) += residual;
      } else if (length > 0) {
        residuals.row(c) += residual / length;
      }
    }
  }
  for (Eigen::Index c = 0; c < k; ++c) {
    const float norm = residuals.row(c).norm();
    if (norm > 0) residuals.row(c) /= norm;
  }
  Eigen::VectorXf v = Eigen::Map<const Eigen::VectorXf>(residuals.data(), k * d);
  const float power = model.power;
  v = v.unaryExpr([power](float a) { return std::copysign(std::pow(std::abs(a), power), a); });
  const float norm = v.norm();
  if (norm > 0) v /= norm;
  return v;
}

std::vector<float> ToUnitVector(const Eigen::VectorXf& v) {
  const double norm = v.cast<double>().norm();
  if (!(norm > 0.0) || !std::isfinite(norm)) return {};
  std::vector<float> out(static_cast<size_t>(v.size()));
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    out[static_cast<size_t>(i)] = static_cast<float>(v[i] / norm);
  }
  return out;
}

std::vector<float> MeanDescriptor(const cv::Mat& descriptors, DescriptorType type) {
  const RowMatrix x = ToInputSpace(descriptors, type);
  return ToUnitVector(x.cast<double>().colwise().sum().transpose().cast<float>());
}

// Step 5: PCA of the keyframes' VLADs through the N x N Gram matrix (N keyframes ≪ K·D).
void TrainPca(const RowMatrix& vlads, const GlobalDescriptorOptions& options,
              GlobalDescriptorModel* model) {
  const Eigen::Index n = vlads.rows();
  const Eigen::Index rank = std::min<Eigen::Index>({options.output_dims, n - 1, vlads.cols()});
  if (options.output_dims == 0 || rank < 1) return;
  const Eigen::RowVectorXf mean = vlads.colwise().mean();
  const RowMatrix centred = vlads.rowwise() - mean;
  const Eigen::MatrixXd gram = (centred * centred.transpose()).cast<double>();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(gram);
  if (eigen.info() != Eigen::Success) return;
  const Eigen::VectorXd& values = eigen.eigenvalues();  // ascending
  const double largest = values[n - 1];
  if (!(largest > 0)) return;
  Eigen::Index kept = 0;
  while (kept < rank && values[n - 1 - kept] > 1e-9 * largest) ++kept;
  model->pca_mean = mean.transpose();
  model->pca_projection.resize(kept, vlads.cols());
  model->pca_whitening.resize(kept);
  const double shrink = options.whitening_shrinkage * largest / static_cast<double>(n);
  for (Eigen::Index i = 0; i < kept; ++i) {
    const double value = values[n - 1 - i];
    const Eigen::VectorXd direction =
        centred.transpose().cast<double>() * eigen.eigenvectors().col(n - 1 - i) / std::sqrt(value);
    model->pca_projection.row(i) = direction.transpose().cast<float>();
    model->pca_whitening[i] =
        static_cast<float>(1.0 / std::sqrt(value / static_cast<double>(n) + shrink));
  }
}

}  // namespace

Status GlobalDescriptorOptions::Validate() const {
  if (clusters < 1 || clusters > 4096) {
    return InvalidArgument("global_descriptor: clusters must be in [1, 4096]");
  }
  if (max_vlad_dims < 1 || max_vlad_dims > (1 << 22)) {
    return InvalidArgument("global_descriptor: max_vlad_dims must be in [1, 4194304]");
  }
  if (output_dims < 0 || output_dims > 4096) {
    return InvalidArgument("global_descriptor: output_dims must be in [0, 4096]");
  }
  if (!(whitening_shrinkage >= 0) || !std::isfinite(whitening_shrinkage)) {
    return InvalidArgument("global_descriptor: whitening_shrinkage must be >= 0");
  }
  if (assignments < 1 || assignments > 16) {
    return InvalidArgument("global_descriptor: assignments must be in [1, 16]");
  }
  if (!(power > 0 && power <= 1))
    return InvalidArgument("global_descriptor: power must be in (0, 1]");
  if (kmeans_iterations < 1) {
    return InvalidArgument("global_descriptor: kmeans_iterations must be >= 1");
  }
  if (max_training_descriptors < 1) {
    return InvalidArgument("global_descriptor: max_training_descriptors must be >= 1");
  }
  return Status::Ok();
}

int GlobalDescriptorModel::output_dim() const {
  if (empty()) return 0;
  if (has_pca()) return static_cast<int>(pca_projection.rows());
  return clusters() * input_dim();
}

Status GlobalDescriptorModel::Validate() const {
  if (empty()) {
    if (pca_mean.size() != 0 || pca_projection.size() != 0 || pca_whitening.size() != 0) {
      return InvalidArgument("global descriptor model: PCA without a vocabulary");
    }
    return Status::Ok();
  }
  if (!centroids.allFinite())
    return InvalidArgument("global descriptor model: non-finite centroid");
  if (!(power > 0 && power <= 1)) {
    return InvalidArgument("global descriptor model: power must be in (0, 1]");
  }
  if (assignments < 1 || assignments > clusters()) {
    return InvalidArgument("global descriptor model: assignments must be in [1, clusters]");
  }
  if (descriptor_type == DescriptorType::kBinary && input_dim() % 8 != 0) {
    return InvalidArgument("global descriptor model: binary input width is not a whole byte count");
  }
  if (!has_pca()) {
    if (pca_mean.size() != 0 || pca_whitening.size() != 0) {
      return InvalidArgument("global descriptor model: PCA mean or whitening without a projection");
    }
    return Status::Ok();
  }
  const Eigen::Index vlad_dim = static_cast<Eigen::Index>(clusters()) * input_dim();
  if (pca_mean.size() != vlad_dim || pca_projection.cols() != vlad_dim ||
      pca_whitening.size() != pca_projection.rows()) {
    return InvalidArgument("global descriptor model: PCA shapes do not match the vocabulary");
  }
  if (!pca_mean.allFinite() || !pca_projection.allFinite() || !pca_whitening.allFinite() ||
      (pca_whitening.array() <= 0).any()) {
    return InvalidArgument("global descriptor model: non-finite or non-positive PCA values");
  }
  return Status::Ok();
}

const char* GlobalDescriptorMethodName(GlobalDescriptorMethod method) {
  return method == GlobalDescriptorMethod::kVlad ? "vlad" : "mean";
}

Result<GlobalDescriptorModel> TrainGlobalDescriptorModel(
    const std::vector<cv::Mat>& keyframe_descriptors, DescriptorType type,
    const GlobalDescriptorOptions& options) {
  VLOC_RETURN_IF_ERROR(options.Validate());
  const int expected_type = type == DescriptorType::kFloat ? CV_32FC1 : CV_8UC1;
  int width = -1;
  size_t total = 0;
  for (size_t i = 0; i < keyframe_descriptors.size(); ++i) {
    const cv::Mat& m = keyframe_descriptors[i];
    if (m.empty()) continue;
    if (m.type() != expected_type || (width >= 0 && m.cols != width)) {
      return InvalidArgument("global descriptor training: descriptors of keyframe " +
                             std::to_string(i) + " are not of the map's type and width");
    }
    width = m.cols;
    total += static_cast<size_t>(m.rows);
  }
  GlobalDescriptorModel model;
  model.descriptor_type = type;
  if (options.method == GlobalDescriptorMethod::kMean || total == 0) return model;

  std::mt19937 rng(options.seed);
  // The training sample: every descriptor, or a uniform draw of max_training_descriptors.
  std::vector<std::pair<size_t, int>> rows;  // (keyframe, row)
  rows.reserve(total);
  for (size_t i = 0; i < keyframe_descriptors.size(); ++i) {
    for (int r = 0; r < keyframe_descriptors[i].rows; ++r) rows.emplace_back(i, r);
  }
  const size_t sample = std::min(total, static_cast<size_t>(options.max_training_descriptors));
  for (size_t i = 0; i < sample; ++i) {  // partial Fisher-Yates
    const size_t j = i + static_cast<size_t>(Uniform(rng) * static_cast<double>(total - i));
    std::swap(rows[i], rows[std::min(j, total - 1)]);
  }
  rows.resize(sample);
  std::sort(rows.begin(), rows.end());
  const int dim = type == DescriptorType::kFloat ? width : width * 8;
  RowMatrix training(static_cast<Eigen::Index>(sample), dim);
  for (size_t i = 0; i < sample; ++i) {
    const cv::Mat& m = keyframe_descriptors[rows[i].first];
    training.row(static_cast<Eigen::Index>(i)) = ToInputSpace(m.row(rows[i].second), type);
  }
  const int k = static_cast<int>(
      std::min<size_t>({static_cast<size_t>(options.clusters),
                        static_cast<size_t>(std::max(1, options.max_vlad_dims / dim)), sample}));
  model.centroids = KMeans(training, k, options.kmeans_iterations, rng);
  model.assignments = std::min(options.assignments, k);
  model.normalize_residuals = options.normalize_residuals;
  model.power = static_cast<float>(options.power);

  std::vector<Eigen::VectorXf> vlads;
  for (const cv::Mat& m : keyframe_descriptors) {
    if (m.empty()) continue;
    Eigen::VectorXf v = Vlad(model, ToInputSpace(m, type));
    if (v.norm() > 0) vlads.push_back(std::move(v));
  }
  RowMatrix stacked(static_cast<Eigen::Index>(vlads.size()), static_cast<Eigen::Index>(k) * dim);
  for (size_t i = 0; i < vlads.size(); ++i) {
    stacked.row(static_cast<Eigen::Index>(i)) = vlads[i].transpose();
  }
  TrainPca(stacked, options, &model);
  return model;
}

std::vector<float> ComputeGlobalDescriptor(const GlobalDescriptorModel& model,
                                           const cv::Mat& descriptors, DescriptorType type) {
  if (descriptors.empty()) return {};
  if (model.empty()) return MeanDescriptor(descriptors, type);
  VLOC_CHECK(type == model.descriptor_type) << "descriptor type differs from the model's";
  const RowMatrix x = ToInputSpace(descriptors, type);
  VLOC_CHECK(x.cols() == model.input_dim())
      << "descriptor width " << x.cols() << " differs from the model's " << model.input_dim();
  const Eigen::VectorXf vlad = Vlad(model, x);
  if (!(vlad.norm() > 0)) return {};
  if (!model.has_pca()) return ToUnitVector(vlad);
  const Eigen::VectorXf projected =
      model.pca_whitening.cwiseProduct(model.pca_projection * (vlad - model.pca_mean));
  return ToUnitVector(projected);
}

}  // namespace vloc
