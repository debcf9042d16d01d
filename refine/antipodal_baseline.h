// The baseline the refiner is compared against: Dex-Net 2.0's antipodal grasp sampler on a depth image (Mahler et
// al., RSS 2017, Sec. V-A and its open implementation's AntipodalDepthImageGraspSampler), as far as the published
// description goes, given the same input as the refiner:
//   per image: Gaussian blur of the depth; depth gradients (Sobel); edge pixels where the gradient is steep;
//              2-D surface normals from the gradient direction;
//   per grasp: the edge pixels within reach of the input (its uncertainty plus the gripper's width), uniformly
//              subsampled to at most max_edge_pixels; every pair of them closer than the gripper's width whose
//              normals both pass the friction-cone test is an antipodal candidate; then cross-entropy-method
//              iterations seeded around the input grasp: an initial population drawn from the candidates with a
//              Gaussian weight around the input, the elite fraction refits a Gaussian over (centre, angle), new
//              samples from it snap to their nearest candidate. Dex-Net ranks with its GQ-CNN; with no network
//              here, candidates are ranked by how well their normals align (the sum of the two contact angles).
#pragma once

#include <cstdint>
#include <optional>

#include <opencv2/core.hpp>

#include <grasp/core/camera.h>
#include <grasp/detect/grasp_rect.h>
#include <grasp/core/gripper.h>

namespace grasp::refine {

struct AntipodalBaselineOptions {
  // The edge test in the scene's units, so that it finds the same contacts at any resolution and distance (fixed
  // before they were measured, docs/refinement.md): the depth blurred by a Gaussian of blur_sigma_mm across (at the
  // frame's median depth), and a pixel is an edge where the blurred depth falls more steeply than edge_slope metres
  // of depth per metre across at that pixel's own depth (2.75: a surface 70 degrees from the image plane). On the
  // simulated scenes (615 px focal length, objects about 0.45 m away, 0.73 mm a pixel) they are the pixel
  // thresholds below.
  double blur_sigma_mm = 0.75;
  double edge_slope = 2.75;
  // The thresholds in pixels, as the check had them until 2026-12-21 (a blur of 1 px, 0.002 m of depth per pixel,
  // CheckAntipodal's walk from 2 px beyond the jaws): what they mean in the scene changes with the pixel's size.
  // Kept for the comparison `grasp bench refine` reports.
  bool pixel_units = false;
  double blur_sigma_px = 1.0;
  double edge_gradient_m_per_px = 0.002;
  // CheckAntipodal walks in from this far beyond each jaw (check_margin_px with pixel_units).
  double check_margin_mm = 1.5;
  double check_margin_px = 2.0;
  double friction_mu = 0.5;
  int max_edge_pixels = 1000;
  int initial_samples = 100;     // Dex-Net 2.0's CEM: 100 initial samples,
  int resamples = 50;            // 50 per iteration,
  double elite_fraction = 0.25;  // the top 25 % refit,
  int iterations = 3;            // 3 iterations
  double sigma_center_px = 6.0, sigma_angle_deg = 12.0;
  uint64_t seed = 0;
};

struct AntipodalBaselinePrepared {
  AntipodalBaselineOptions options;
  Intrinsics intrinsics;
  cv::Mat z_filled;  // filled z-depth, CV_32F
  cv::Mat gx, gy;    // blurred depth gradients (m / px)
  cv::Mat edges;     // CV_8U
};

AntipodalBaselinePrepared PrepareAntipodalBaseline(const cv::Mat& z_filled, const Intrinsics& K,
                                                   const AntipodalBaselineOptions& opt);

struct AntipodalBaselineResult {
  bool found = false;                  // a sample passed the friction-cone test
  GraspRect rect;                      // centre at the contacts' midpoint, w the contact distance in pixels
  Eigen::Vector2d contact1, contact2;  // pixels
  double opening_mm = 0;               // contact distance in metres from back-projected contacts
  double angle1_rad = 0, angle2_rad = 0;
};

AntipodalBaselineResult RunAntipodalBaseline(const AntipodalBaselinePrepared& p, const GraspRect& input,
                                             const GripperModel& gripper, const AntipodalBaselineOptions& opt);

}  // namespace grasp::refine
