#pragma once

// The global descriptor of an image (a map keyframe, or a query), used for retrieval
// (MapIndex::Retrieve: cosine similarity, as one matrix product).
//
// VLAD (Jégou et al., "Aggregating local descriptors into a compact image representation",
// CVPR 2010), with the improvements of Arandjelović and Zisserman ("All about VLAD", CVPR 2013)
// and Jégou and Chum ("Negative evidence and co-occurrences in image retrieval", ECCV 2012):
//   1. a vocabulary of K centroids c_k, trained by k-means (k-means++ seeding, Lloyd's
//      iterations) on the map's own local descriptors at map-build time;
//   2. v_k = Σ_{x : c_k ∈ NN_r(x)} (x − c_k), the residuals summed per cluster (K·D values),
//      each descriptor counted in its r nearest clusters (multiple assignment, Jégou et al.,
//      PAMI 2012; r = 1 is plain VLAD), optionally each residual scaled to unit length first
//      (residual normalisation, Delhumeau et al., "Revisiting the VLAD image representation",
//      ACM MM 2013);
//   3. intra-normalisation: each v_k scaled to unit L2 norm (bursty features vote once per
//      cluster instead of drowning the others);
//   4. power law (α = 0.5: the signed square root): v ← sign(v)·|v|^α, then L2 over all K·D;
//   5. PCA-whitening learned from the map keyframes' VLADs: y = W·P·(v − μ), P the top principal
//      directions (at most keyframes − 1 of them), W = diag(1 / sqrt(σ_i² + s·σ_0²)), the
//      shrinkage s damping the directions of least variance; then L2.
// Binary descriptors (ORB, CV_8U) enter as their bits, each as +1 / −1 (8 floats per byte), so
// the same Euclidean machinery applies.
//
// An empty model is the mean descriptor: the L2-normalised mean of the rows (for binary rows the
// mean of the ±1 bits). It needs no training, and is what maps of format 1.0 carry.

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "vloc/features/types.h"
#include "vloc/util/status.h"

namespace vloc {

enum class GlobalDescriptorMethod {
  kVlad,  // the VLAD of the header comment, over a trained vocabulary
  kMean,  // the L2-normalised mean descriptor (an empty model)
};

// Defaults chosen on the test world (small preset, XFeat, map from day, 200 keyframes, queries
// every 5th frame of night, dusk, season and fog; `vloc map eval-retrieval --retrain`): K = 128
// gave the best recall@1 at night and in fog (K = 32: 47.5 / 45 %, 64: 67.5 / 50 %, 128: 77.5 /
// 55 %); 128 dimensions equalled 199 at recall@10 with better recall@1; whitening shrinkage 0.03
// lifted night recall@10 from 90 to 95 % over 0.1 (full whitening, 0, and 0.3 or more were
// worse); multiple assignment, residual normalisation, α = 0.3, database-side augmentation and
// PCA on several views per keyframe lowered recall. The vocabulary's seed matters: over k-means
// seeds 1, 2, 3 recall@10 was 95 / 92.5 / 97.5 % at night and 95 / 90 / 97.5 % in fog (40
// queries per session: one query is 2.5 %). Training costs about 2-4 s for 200 keyframes on two
// busy cores (20 ms per keyframe); 10 iterations on 30000 descriptors halve that but lost fog
// recall@10 (95 -> 90 %).
struct GlobalDescriptorOptions {
  GlobalDescriptorMethod method = GlobalDescriptorMethod::kVlad;
  int clusters = 128;  // K, the vocabulary size
  // K·D at most this: K shrinks for wider descriptors (256-bit ORB, 256-float SuperPoint: K =
  // 32), which bounds the model's bytes in the map file at about max_vlad_dims · (R + 4).
  int max_vlad_dims = 8192;
  int assignments = 1;  // r, nearest clusters each descriptor adds its residual to (step 2)
  bool normalize_residuals = false;  // step 2: unit residuals
  double power = 0.5;                // α of step 4, in (0, 1]
  // Dimensions after PCA-whitening; also at most keyframes − 1. 0: no PCA, the K·D VLAD itself.
  int output_dims = 128;
  // Whitening shrinkage s (step 5): 0 whitens fully, larger keeps more of the PCA's own
  // weighting. Full whitening over a few hundred keyframes amplifies directions of little
  // variance that a change of lighting moves most.
  double whitening_shrinkage = 0.03;
  int kmeans_iterations = 20;
  // k-means runs on at most this many descriptors, drawn uniformly (with the seed) from all
  // keyframes: the centroids settle long before every descriptor is seen.
  int max_training_descriptors = 60000;
  unsigned seed = 1;
  Status Validate() const;
};

// Row-major float matrix (one row per centroid or per principal direction).
using GlobalDescriptorMatrix =
    Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct GlobalDescriptorModel {
  DescriptorType descriptor_type = DescriptorType::kFloat;  // what it was trained on
  // K x D vocabulary in the input space: float rows as they are, binary rows as ±1 bits
  // (D = 8 · bytes).
  GlobalDescriptorMatrix centroids;
  int assignments = 1;               // r of step 2
  bool normalize_residuals = false;  // step 2
  float power = 0.5F;                // α of step 4
  // PCA of the (power-normalised) K·D VLADs; empty when output_dims was 0 or the training set
  // had fewer than two keyframes. projection: one unit row per kept direction, most variance
  // first; whitening: the scale of each.
  Eigen::VectorXf pca_mean;
  GlobalDescriptorMatrix pca_projection;
  Eigen::VectorXf pca_whitening;

  // An empty model gives the mean descriptor.
  bool empty() const { return centroids.size() == 0; }
  int clusters() const { return static_cast<int>(centroids.rows()); }
  // Floats per local descriptor in the input space (D).
  int input_dim() const { return static_cast<int>(centroids.cols()); }
  bool has_pca() const { return pca_projection.size() != 0; }
  // Length of the global descriptor this model computes; 0 for an empty model (the mean
  // descriptor's length is that of the input rows).
  int output_dim() const;
  // Shapes agree with each other and values are finite; the first problem found.
  Status Validate() const;
};

// Trains the vocabulary and the PCA from the local descriptors of every map keyframe (one
// cv::Mat per keyframe: CV_32F rows for kFloat, CV_8U rows for kBinary; empty ones are
// skipped). Deterministic for a given seed and input. method kMean gives an empty model. K is
// min(clusters, max_vlad_dims / D, number of descriptors); no descriptors at all give an empty
// model.
// InvalidArgument when the options are invalid or a matrix is not of `type`.
Result<GlobalDescriptorModel> TrainGlobalDescriptorModel(
    const std::vector<cv::Mat>& keyframe_descriptors, DescriptorType type,
    const GlobalDescriptorOptions& options);

// The global descriptor of one image's local descriptors, L2-normalised. With an empty model, the
// mean descriptor; otherwise the VLAD of the header comment, of length model.output_dim().
// Empty when there are no rows (or they sum to zero). Precondition (checked): the rows are of
// `type`, and for a non-empty model of its type and input width.
std::vector<float> ComputeGlobalDescriptor(const GlobalDescriptorModel& model,
                                           const cv::Mat& descriptors, DescriptorType type);

const char* GlobalDescriptorMethodName(GlobalDescriptorMethod method);  // "vlad" | "mean"

}  // namespace vloc
