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
  double blur_sigma_px = 1.0;
  double edge_gradient_m_per_px = 0.002;  // a depth step steeper than this is an edge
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
