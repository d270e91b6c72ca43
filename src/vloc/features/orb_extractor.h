#pragma once

// ORB features spread evenly over the image, as ORB-SLAM extracts them (Mur-Artal et al., "ORB-SLAM:
// a versatile and accurate monocular SLAM system", T-RO 2015, section III and the extractor of its
// code; Rublee et al., "ORB: an efficient alternative to SIFT or SURF", ICCV 2011).
//
// Per pyramid level (level l is the input resized by 1 / scale_factor^l):
//   1. FAST-9 corners in cells of about `cell_size_px`; a cell keeps the corners of score >=
//      `ini_fast_threshold` and, when it has none, those of score >= `min_fast_threshold`. This lets
//      dark and low-contrast parts of the image, where a fixed threshold of 20 finds almost nothing,
//      still contribute corners. (One FAST pass over the level at the initial threshold, then one
//      at the lower threshold per run of empty cells along a cell row.)
//   2. The level's budget (features per level proportional to the level's area, deficits of levels
//      that have too few corners given to the others) is spread with a quadtree: all nodes are
//      split in rounds, then the most populated first, until there are as many nodes as the
//      budget; the strongest corner of every node is kept.
//   3. Orientation by the intensity centroid of a circular patch of radius 15 px; descriptors are
//      rBRIEF (cv::ORB::compute on the level image, 256 bits = 32 bytes).
//
// Results: FeatureSet with DescriptorType::kBinary, CV_8U descriptors of 32 bytes per row, model
// "orb". Keypoint x, y are level-0 pixels (centre of the top-left pixel at (0, 0)); octave is the
// level; scale = scale_factor^octave; score the FAST score; angle_deg in [0, 360), measured from the
// x axis towards y (image down), as OpenCV's KeyPoint::angle.

#include <vector>

#include "vloc/features/types.h"
#include "vloc/util/status.h"

namespace vloc {

struct OrbExtractorOptions {
  int num_features = 1000;        // over all levels; fewer when the image has fewer corners
  double scale_factor = 1.2;      // between consecutive pyramid levels, > 1
  int num_levels = 8;             // >= 1
  int ini_fast_threshold = 20;    // FAST intensity threshold tried first in every cell
  int min_fast_threshold = 7;     // fallback of cells without corners at ini_fast_threshold
  int edge_threshold_px = 19;     // no keypoint closer than this to a level's border (>= 16)
  int cell_size_px = 30;          // side of the FAST cells, level pixels
  Status Validate() const;
};

// Counts per call, for diagnostics and tests.
struct OrbExtractionStats {
  std::vector<int> candidates_per_level;  // FAST corners after the per-cell threshold rule
  std::vector<int> target_per_level;      // budget after redistribution
  std::vector<int> kept_per_level;        // keypoints returned
  int num_retry_cells = 0;                // cells that used min_fast_threshold
  int num_cells = 0;
  double pyramid_ms = 0.0;                // wall time of the stages
  double detect_ms = 0.0;
  double distribute_ms = 0.0;             // quadtree and orientation
  double describe_ms = 0.0;
};

class OrbExtractor {
 public:
  // Fails with kInvalidArgument when the options do not validate.
  static Result<OrbExtractor> Create(const OrbExtractorOptions& options);

  // `image`: CV_8UC1 gray, or CV_8UC3 BGR (converted to gray). Empty, non-8-bit or other channel
  // counts fail with kInvalidArgument. Images too small for a detection window (or black ones)
  // give an empty FeatureSet, not an error. Thread-safe: the extractor holds no per-call state.
  Result<FeatureSet> Extract(const cv::Mat& image, OrbExtractionStats* stats = nullptr) const;

  const OrbExtractorOptions& options() const { return options_; }
  // scale_factor^octave, octave in [0, num_levels).
  float LevelScale(int octave) const;

 private:
  explicit OrbExtractor(const OrbExtractorOptions& options);

  OrbExtractorOptions options_;
  std::vector<float> level_scales_;
  std::vector<double> level_weights_;  // share of num_features, sums to 1
  std::vector<int> disc_half_width_;   // of the orientation disc per row offset (DiscHalfWidths)
};

}  // namespace vloc
