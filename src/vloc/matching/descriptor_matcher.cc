#include "vloc/matching/descriptor_matcher.h"

#include <Eigen/Core>
#include <opencv2/core/hal/hal.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>

namespace vloc {
namespace {

// Query rows per distance block: bounds the block to kBlockRows x train.rows floats.
constexpr int kBlockRows = 256;
constexpr float kInf = std::numeric_limits<float>::infinity();

using RowMatrixXf = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Hamming distances by 64-bit popcount. The x86-64 baseline lacks the POPCNT instruction
// (without it __builtin_popcountll is a bit-twiddling routine, 6x slower, and OpenCV's
// normHamming is slower still per pair), so a POPCNT build of the loop is chosen at run time.
#if defined(__x86_64__) || defined(__i386__)
#define VLOC_HAVE_POPCNT_DISPATCH 1
#define VLOC_TARGET_POPCNT __attribute__((target("popcnt")))
#else
#define VLOC_HAVE_POPCNT_DISPATCH 0
#define VLOC_TARGET_POPCNT
#endif

inline uint64_t Load64(const uchar* p) {
  uint64_t v;
  std::memcpy(&v, p, sizeof(v));
  return v;
}

inline int HammingWords(const uchar* a, const uchar* b, int words) {
  int bits = 0;
  for (int w = 0; w < words; ++w) bits += __builtin_popcountll(Load64(a + 8 * w) ^ Load64(b + 8 * w));
  return bits;
}

// out[j] = distance of `row` to train row j, for descriptors of `words` 64-bit words.
inline void HammingRowImpl(const uchar* row, const cv::Mat& train, int words, float* out) {
  for (int j = 0; j < train.rows; ++j) {
    out[j] = static_cast<float>(HammingWords(row, train.ptr<uchar>(j), words));
  }
}
VLOC_TARGET_POPCNT void HammingRowPopcnt(const uchar* row, const cv::Mat& train, int words,
                                         float* out) {
  HammingRowImpl(row, train, words, out);
}
void HammingRowGeneric(const uchar* row, const cv::Mat& train, int words, float* out) {
  HammingRowImpl(row, train, words, out);
}
VLOC_TARGET_POPCNT int HammingWordsPopcnt(const uchar* a, const uchar* b, int words) {
  return HammingWords(a, b, words);
}

bool CpuHasPopcnt() {
#if VLOC_HAVE_POPCNT_DISPATCH
  static const bool has_popcnt = __builtin_cpu_supports("popcnt") != 0;
  return has_popcnt;
#else
  return false;
#endif
}

// Best and second-best distance of one query; index of the best.
struct BestTwo {
  float best = kInf;
  float second = kInf;
  int best_index = -1;
};

Status CheckMatrix(const cv::Mat& m, DescriptorType type, const char* name) {
  const int expected = type == DescriptorType::kFloat ? CV_32FC1 : CV_8UC1;
  if (!m.empty() && m.type() != expected) {
    return InvalidArgument(std::string("match: ") + name + " descriptors have type " +
                           std::to_string(m.type()) + ", expected " +
                           (type == DescriptorType::kFloat ? "CV_32FC1" : "CV_8UC1"));
  }
  return Status::Ok();
}

// Distances (squared L2 for float, bits for binary) of query rows [begin, begin + block.rows)
// to all train rows, into `block` (CV_32F).
void DistanceBlock(const cv::Mat& query, const cv::Mat& train, DescriptorType type, int begin,
                   const Eigen::VectorXf& train_norms, cv::Mat& block) {
  const int rows = block.rows;
  if (type == DescriptorType::kBinary) {
    if (query.cols % 8 != 0) {
      cv::Mat bits;
      cv::batchDistance(query.rowRange(begin, begin + rows), train, bits, CV_32S, cv::noArray(),
                        cv::NORM_HAMMING);
      bits.convertTo(block, CV_32F);
      return;
    }
    const bool popcnt = CpuHasPopcnt();
    for (int i = 0; i < rows; ++i) {
      (popcnt ? HammingRowPopcnt : HammingRowGeneric)(query.ptr<uchar>(begin + i), train,
                                                     query.cols / 8, block.ptr<float>(i));
    }
    return;
  }
  const int dims = query.cols;
  const Eigen::Map<const RowMatrixXf> q(query.ptr<float>(begin), rows, dims);
  const Eigen::Map<const RowMatrixXf> t(train.ptr<float>(), train.rows, dims);
  Eigen::Map<RowMatrixXf> out(block.ptr<float>(), rows, train.rows);
  out.noalias() = q * t.transpose();  // similarities a.b
  for (int i = 0; i < rows; ++i) {
    const float query_norm = q.row(i).squaredNorm();
    float* row = block.ptr<float>(i);
    for (int j = 0; j < train.rows; ++j) {
      row[j] = std::max(0.0F, query_norm + train_norms[j] - 2.0F * row[j]);
    }
  }
}

}  // namespace

Status DescriptorMatchOptions::Validate() const {
  if (!(ratio > 0.0F && ratio <= 1.0F)) {
    return InvalidArgument("match: ratio must be in (0, 1], got " + std::to_string(ratio));
  }
  if (!(max_distance >= 0.0F)) {
    return InvalidArgument("match: max_distance must be >= 0, got " +
                           std::to_string(max_distance));
  }
  return Status::Ok();
}

int HammingDistance(const uchar* a, const uchar* b, int bytes) {
  if (bytes % 8 != 0) return cv::hal::normHamming(a, b, bytes);
  return CpuHasPopcnt() ? HammingWordsPopcnt(a, b, bytes / 8) : HammingWords(a, b, bytes / 8);
}

Result<std::vector<Match>> MatchDescriptors(const cv::Mat& query, const cv::Mat& train,
                                            DescriptorType type,
                                            const DescriptorMatchOptions& options) {
  VLOC_RETURN_IF_ERROR(options.Validate());
  VLOC_RETURN_IF_ERROR(CheckMatrix(query, type, "query"));
  VLOC_RETURN_IF_ERROR(CheckMatrix(train, type, "train"));
  if (query.rows == 0 || train.rows == 0) return std::vector<Match>();
  if (query.cols != train.cols) {
    return InvalidArgument("match: query descriptors have " + std::to_string(query.cols) +
                           " columns, train descriptors " + std::to_string(train.cols));
  }
  const cv::Mat q = query.isContinuous() ? query : query.clone();
  const cv::Mat t = train.isContinuous() ? train : train.clone();

  // Squared distances for float descriptors: compare against squared thresholds.
  const bool squared = type == DescriptorType::kFloat;
  const float ratio = squared ? options.ratio * options.ratio : options.ratio;
  const float max_distance = squared ? options.max_distance * options.max_distance
                                     : options.max_distance;

  Eigen::VectorXf train_norms;
  if (squared) {
    train_norms = Eigen::Map<const RowMatrixXf>(t.ptr<float>(), t.rows, t.cols)
                      .rowwise()
                      .squaredNorm();
  }
  std::vector<BestTwo> best(q.rows);
  std::vector<float> train_best(t.rows, kInf);
  std::vector<int> train_best_query(t.rows, -1);
  cv::Mat block;
  for (int begin = 0; begin < q.rows; begin += kBlockRows) {
    const int rows = std::min(kBlockRows, q.rows - begin);
    block.create(rows, t.rows, CV_32F);
    DistanceBlock(q, t, type, begin, train_norms, block);
    for (int i = 0; i < rows; ++i) {
      const float* row = block.ptr<float>(i);
      BestTwo& b = best[begin + i];
      for (int j = 0; j < t.rows; ++j) {
        const float d = row[j];
        if (d < b.best) {
          b.second = b.best;
          b.best = d;
          b.best_index = j;
        } else if (d < b.second) {
          b.second = d;
        }
        if (d < train_best[j]) {
          train_best[j] = d;
          train_best_query[j] = begin + i;
        }
      }
    }
  }

  std::vector<Match> matches;
  for (int i = 0; i < q.rows; ++i) {
    const BestTwo& b = best[i];
    if (b.best_index < 0 || b.best > max_distance) continue;
    // A second best must exist to reject; with one train row the ratio test passes.
    if (options.ratio < 1.0F && t.rows > 1 && !(b.best < ratio * b.second)) continue;
    if (options.mutual && train_best_query[b.best_index] != i) continue;
    matches.push_back({i, b.best_index, squared ? std::sqrt(b.best) : b.best});
  }
  return matches;
}

Result<std::vector<Match>> MatchFeatures(const FeatureSet& query, const FeatureSet& train,
                                         const DescriptorMatchOptions& options) {
  if (query.descriptor_type != train.descriptor_type) {
    return InvalidArgument("match: cannot match " + query.model + " descriptors against " +
                           train.model + " descriptors (different descriptor types)");
  }
  return MatchDescriptors(query.descriptors, train.descriptors, query.descriptor_type, options);
}

}  // namespace vloc
