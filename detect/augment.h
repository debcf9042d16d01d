// Training views and inference inputs for the detector, torch-free.
//
// A training view is a `crop_px` x `crop_px` square cut from the encoded frame (R, G, D; see rgbd_encoding.h) at a
// random place, turned, scaled and flipped at random, resized to the network's `input_px`, with depth noise added.
// The crop is never centred on a ground-truth rectangle: its centre is drawn uniformly over the frame's central
// region (`max_shift_px` from the frame's centre in x and y), independently of the labels. All geometric changes
// are one affine map from frame pixels to view pixels, applied to the image (bilinear, border replicated) and to
// the rectangles' corners alike; rectangles whose centre leaves the view are dropped.
//
// At inference the whole frame is searched: the frame is scaled by input_px / crop_px (the scale of training) and
// padded on the right and bottom to a multiple of the network's stride with replicated borders; FrameToInput
// returns the scale so detections map back to the frame's pixels.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include <opencv2/core.hpp>

#include <grasp/detect/grasp_rect.h>

namespace grasp {

struct AugmentOptions {
  int crop_px = 360;
  int input_px = 320;
  double max_shift_px = 80;  // crop centre within this of the frame centre (x and y), uniform
  double rotate_deg = 180;   // uniform in [-rotate_deg, rotate_deg]
  double scale_min = 0.9, scale_max = 1.1;
  bool flip = true;           // horizontal flip with probability 1/2
  double depth_noise = 0.01;  // Gaussian noise on the encoded depth channel (0.01 = 2 mm at the 0.10 m span)
  // Probability that a view of an RGB-D frame loses its depth: the D channel becomes the "no depth" value 0.5
  // everywhere (what an RGB-only view carries), so the network also learns to rank grasps from R and G alone.
  double depth_dropout = 0;
  void Check() const;  // throws InputError naming the field
};

// Where a sample's training views come from. Whole frames (the default) are cropped anywhere within max_shift_px
// of their centre with replicated borders. A pre-cut view (the Cornell supplement) has "no image" outside it: the
// crop centre moves at most `max_shift_px` (>= 0 overrides the options') and whatever falls outside the view is
// the no-image value R = G = 0, D = 0.5 (black, no depth), the same as the view's own black fill.
struct ViewSource {
  bool fill_no_image = false;
  double max_shift_px = -1;
};
// The encoded value of "no image / no depth there": R = G = 0, D = 0.5.
inline constexpr float kNoImageDepth = 0.5f;

struct TrainingView {
  cv::Mat image;                 // input_px x input_px, CV_32FC3 (R, G, D) in [0, 1]
  std::vector<GraspRect> rects;  // in view pixels
};

// `encoded`: CV_32FC3 from EncodeRgbd (or CV_8UC3 holding it times 255). `rects` in frame pixels.
TrainingView MakeTrainingView(const cv::Mat& encoded, const std::vector<GraspRect>& rects, const AugmentOptions& opt,
                              std::mt19937_64* rng, const ViewSource& source = {});
// Takes from `rng` exactly what MakeTrainingView would, without rendering the view: a process of a data-parallel
// run skips the views of its batch that the other processes train on, its generator staying in step with theirs.
void SkipTrainingView(const AugmentOptions& opt, std::mt19937_64* rng);
// Deterministic view for validation: the frame's centre crop, no augmentation (the labels do not place it).
TrainingView MakeCentreView(const cv::Mat& encoded, const std::vector<GraspRect>& rects, const AugmentOptions& opt);

struct FrameInput {
  cv::Mat image;  // CV_32FC3, width and height multiples of `stride`
  double scale;   // input pixels per frame pixel
};
FrameInput FrameToInput(const cv::Mat& encoded, const AugmentOptions& opt, int stride = 32);

// Applies a 2 x 3 affine map to a rectangle through its corners (the result is refitted by FromCorners).
GraspRect TransformRect(const GraspRect& r, const cv::Matx23d& a);

}  // namespace grasp
