#include "vloc/mapping/subpixel_refine.h"

#include <Eigen/Dense>
#include <cmath>
#include <vector>

#include "vloc/util/check.h"

namespace vloc {
namespace {

// Bilinear samples of the (2 * h + 1)^2 patch centred at `center`, row-major; false when any
// sample needs a pixel outside the image.
bool SamplePatch(const cv::Mat& image, const cv::Point2d& center, int h, std::vector<double>* out) {
  const double x0 = center.x - h, y0 = center.y - h;
  const int ix = static_cast<int>(std::floor(x0)), iy = static_cast<int>(std::floor(y0));
  const int size = 2 * h + 1;
  if (ix < 0 || iy < 0 || ix + size >= image.cols || iy + size >= image.rows) return false;
  const double fx = x0 - ix, fy = y0 - iy;
  const double w00 = (1 - fx) * (1 - fy), w01 = fx * (1 - fy), w10 = (1 - fx) * fy, w11 = fx * fy;
  out->resize(static_cast<size_t>(size) * size);
  for (int r = 0; r < size; ++r) {
    const uchar* a = image.ptr<uchar>(iy + r) + ix;
    const uchar* b = image.ptr<uchar>(iy + r + 1) + ix;
    for (int c = 0; c < size; ++c) {
      (*out)[r * size + c] = w00 * a[c] + w01 * a[c + 1] + w10 * b[c] + w11 * b[c + 1];
    }
  }
  return true;
}

// Bilinear samples at center + step * (c - h, r - h), row-major; false when any sample needs a
// pixel outside the image. step 1 is SamplePatch.
bool SampleScaledPatch(const cv::Mat& image, const cv::Point2d& center, int h, double step,
                       std::vector<double>* out) {
  if (step == 1.0) return SamplePatch(image, center, h, out);
  const int size = 2 * h + 1;
  const double reach = step * h;
  if (center.x - reach < 0 || center.y - reach < 0 || center.x + reach + 1 >= image.cols ||
      center.y + reach + 1 >= image.rows) {
    return false;
  }
  out->resize(static_cast<size_t>(size) * size);
  for (int r = 0; r < size; ++r) {
    const double y = center.y + step * (r - h);
    const int iy = static_cast<int>(std::floor(y));
    const double fy = y - iy;
    const uchar* a = image.ptr<uchar>(iy);
    const uchar* b = image.ptr<uchar>(iy + 1);
    for (int c = 0; c < size; ++c) {
      const double x = center.x + step * (c - h);
      const int ix = static_cast<int>(std::floor(x));
      const double fx = x - ix;
      (*out)[r * size + c] = (1 - fy) * ((1 - fx) * a[ix] + fx * a[ix + 1]) + fy * ((1 - fx) * b[ix] + fx * b[ix + 1]);
    }
  }
  return true;
}

// Mean and sqrt(sum of squared deviations) of v.
void Moments(const std::vector<double>& v, double* mean, double* norm) {
  double s = 0;
  for (double x : v) s += x;
  *mean = s / v.size();
  double q = 0;
  for (double x : v) q += (x - *mean) * (x - *mean);
  *norm = std::sqrt(q);
}

// ZNCC of the zero-mean reference `t` (norm t_norm) with patch `p`; -1 for a flat patch.
double Zncc(const std::vector<double>& t, double t_norm, const std::vector<double>& p) {
  double mean, norm;
  Moments(p, &mean, &norm);
  if (!(norm > 1e-9) || !(t_norm > 1e-9)) return -1.0;
  double cross = 0;
  for (size_t i = 0; i < t.size(); ++i) cross += t[i] * (p[i] - mean);
  return cross / (t_norm * norm);
}

}  // namespace

Status SubpixelOptions::Validate() const {
  if (half_window < 1) return InvalidArgument("sub-pixel refinement: half_window must be >= 1");
  if (search_px < 1) return InvalidArgument("sub-pixel refinement: search_px must be >= 1");
  if (iterations < 0) return InvalidArgument("sub-pixel refinement: iterations must be >= 0");
  if (!(min_score > -1 && min_score <= 1))
    return InvalidArgument("sub-pixel refinement: min_score must be in (-1, 1]");
  if (!(min_stddev >= 0)) return InvalidArgument("sub-pixel refinement: min_stddev must be >= 0");
  return Status::Ok();
}

SubpixelAlignment AlignPatch(const cv::Mat& reference, const cv::Point2d& reference_px,
                             const cv::Mat& target, const cv::Point2d& guess_px,
                             const SubpixelOptions& options, double scale) {
  VLOC_CHECK(reference.type() == CV_8UC1 && target.type() == CV_8UC1);
  VLOC_CHECK(scale > 0) << "AlignPatch: scale must be > 0";
  SubpixelAlignment result;
  const int h = options.half_window, size = 2 * h + 1, n = size * size;
  std::vector<double> t;
  // The reference sampled at 1 / scale: its content at the target's size.
  if (!SampleScaledPatch(reference, reference_px, h, 1.0 / scale, &t)) return result;
  double t_mean, t_norm;
  Moments(t, &t_mean, &t_norm);
  if (t_norm / std::sqrt(static_cast<double>(n)) < options.min_stddev) return result;
  std::vector<double> t0(t);  // zero mean
  for (double& v : t0) v -= t_mean;

  // Integer search.
  const int r = options.search_px, span = 2 * r + 1;
  std::vector<double> scores(static_cast<size_t>(span) * span, -2.0);
  std::vector<double> p;
  int best = -1;
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) {
      if (!SamplePatch(target, guess_px + cv::Point2d(dx, dy), h, &p)) continue;
      const int index = (dy + r) * span + (dx + r);
      scores[index] = Zncc(t0, t_norm, p);
      if (best < 0 || scores[index] > scores[best]) best = index;
    }
  }
  if (best < 0) return result;
  const int bx = best % span - r, by = best / span - r;
  if (std::abs(bx) == r || std::abs(by) == r) return result;  // maximum not enclosed
  const cv::Point2d start = guess_px + cv::Point2d(bx, by);

  // Gauss-Newton on residual_i = gain * I(q_i + x) + bias - T_i over (x, y, gain, bias), with
  // the image gradient from central differences of a patch one pixel larger.
  cv::Point2d x = start;
  std::vector<double> big;
  if (!SamplePatch(target, x, h + 1, &big)) return result;
  double mean, norm;
  {
    std::vector<double> inner(n);
    for (int rr = 0; rr < size; ++rr)
      for (int c = 0; c < size; ++c) inner[rr * size + c] = big[(rr + 1) * (size + 2) + c + 1];
    Moments(inner, &mean, &norm);
  }
  if (!(norm > 1e-9)) return result;
  double gain = t_norm / norm, bias = t_mean - gain * mean;
  for (int it = 0; it < options.iterations; ++it) {
    if (!SamplePatch(target, x, h + 1, &big)) return result;
    Eigen::Matrix4d H = Eigen::Matrix4d::Zero();
    Eigen::Vector4d g = Eigen::Vector4d::Zero();
    const int bs = size + 2;
    for (int rr = 0; rr < size; ++rr) {
      for (int c = 0; c < size; ++c) {
        const int k = (rr + 1) * bs + c + 1;
        const double value = big[k];
        const double ix = 0.5 * (big[k + 1] - big[k - 1]), iy = 0.5 * (big[k + bs] - big[k - bs]);
        const Eigen::Vector4d j(gain * ix, gain * iy, value, 1.0);
        const double residual = gain * value + bias - t[rr * size + c];
        H += j * j.transpose();
        g += j * residual;
      }
    }
    const Eigen::Vector4d step = H.ldlt().solve(-g);
    if (!step.allFinite()) return result;
    x += cv::Point2d(step(0), step(1));
    gain += step(2);
    bias += step(3);
    if (std::abs(x.x - start.x) > 1.0 || std::abs(x.y - start.y) > 1.0) return result;  // diverged
    if (step.head<2>().norm() < 1e-3) break;
  }
  if (!SamplePatch(target, x, h, &p)) return result;
  result.score = Zncc(t0, t_norm, p);
  result.position_px = x;
  result.ok = result.score >= options.min_score;
  return result;
}

}  // namespace vloc
