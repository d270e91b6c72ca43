#include "vloc/dataset/image_degradation.h"

#include <opencv2/imgproc.hpp>

#include <cmath>

#include "vloc/util/check.h"

namespace vloc {

Status DegradationOptions::Validate() const {
  if (!(gamma > 0) || !std::isfinite(gamma)) return InvalidArgument("degradation gamma must be > 0");
  if (!(gain >= 0) || !std::isfinite(gain)) return InvalidArgument("degradation gain must be >= 0");
  if (!(noise_sigma >= 0) || !std::isfinite(noise_sigma)) {
    return InvalidArgument("degradation noise must be >= 0");
  }
  if (!(blur_sigma_px >= 0) || !std::isfinite(blur_sigma_px)) {
    return InvalidArgument("degradation blur must be >= 0");
  }
  return Status::Ok();
}

DegradationOptions NightDegradation() {
  DegradationOptions options;
  options.gamma = 2.2;
  options.gain = 0.35;
  options.noise_sigma = 4.0;
  options.blur_sigma_px = 1.2;
  return options;
}

cv::Mat DegradeImage(const cv::Mat& image, const DegradationOptions& options, uint64_t frame) {
  VLOC_CHECK(options.Validate().ok()) << options.Validate().ToString();
  VLOC_CHECK(image.depth() == CV_8U && (image.channels() == 1 || image.channels() == 3))
      << "DegradeImage takes 8-bit gray or colour images";
  cv::Mat work;
  image.convertTo(work, CV_32F, 1.0 / 255.0);
  if (options.blur_sigma_px > 0) cv::GaussianBlur(work, work, cv::Size(0, 0), options.blur_sigma_px);
  cv::pow(work, options.gamma, work);
  work *= options.gain;
  if (options.noise_sigma > 0) {
    cv::Mat noise(work.size(), work.type());
    cv::RNG rng(options.seed * 0x9E3779B97F4A7C15ULL + frame + 1);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, options.noise_sigma / 255.0);
    work += noise;
  }
  cv::Mat out;
  work.convertTo(out, CV_8U, 255.0);  // saturates to [0, 255]
  return out;
}

}  // namespace vloc
