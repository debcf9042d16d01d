#include <grasp/calibrate/markers.h>

#include <algorithm>
#include <cmath>
#include <map>

#include <opencv2/aruco.hpp>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <grasp/core/io_util.h>

namespace grasp::calibrate {

namespace {

const std::map<std::string, int>& Dictionaries() {
  static const std::map<std::string, int> m = {{"DICT_4X4_50", cv::aruco::DICT_4X4_50},
                                               {"DICT_4X4_100", cv::aruco::DICT_4X4_100},
                                               {"DICT_4X4_250", cv::aruco::DICT_4X4_250},
                                               {"DICT_4X4_1000", cv::aruco::DICT_4X4_1000},
                                               {"DICT_5X5_50", cv::aruco::DICT_5X5_50},
                                               {"DICT_5X5_100", cv::aruco::DICT_5X5_100},
                                               {"DICT_5X5_250", cv::aruco::DICT_5X5_250},
                                               {"DICT_5X5_1000", cv::aruco::DICT_5X5_1000},
                                               {"DICT_6X6_50", cv::aruco::DICT_6X6_50},
                                               {"DICT_6X6_100", cv::aruco::DICT_6X6_100},
                                               {"DICT_6X6_250", cv::aruco::DICT_6X6_250},
                                               {"DICT_6X6_1000", cv::aruco::DICT_6X6_1000},
                                               {"DICT_7X7_50", cv::aruco::DICT_7X7_50},
                                               {"DICT_7X7_250", cv::aruco::DICT_7X7_250},
                                               {"DICT_ARUCO_ORIGINAL", cv::aruco::DICT_ARUCO_ORIGINAL},
                                               {"DICT_APRILTAG_16h5", cv::aruco::DICT_APRILTAG_16h5},
                                               {"DICT_APRILTAG_25h9", cv::aruco::DICT_APRILTAG_25h9},
                                               {"DICT_APRILTAG_36h10", cv::aruco::DICT_APRILTAG_36h10},
                                               {"DICT_APRILTAG_36h11", cv::aruco::DICT_APRILTAG_36h11}};
  return m;
}

cv::Ptr<cv::aruco::Dictionary> GetDictionary(const std::string& name) {
  const auto it = Dictionaries().find(name);
  if (it == Dictionaries().end()) throw InputError("marker: unknown dictionary \"" + name + "\"");
  return cv::aruco::getPredefinedDictionary(static_cast<cv::aruco::PREDEFINED_DICTIONARY_NAME>(it->second));
}

cv::Ptr<cv::aruco::CharucoBoard> MakeCharuco(const MarkerSpec& s) {
  return cv::aruco::CharucoBoard::create(s.cols, s.rows, static_cast<float>(s.square_m), static_cast<float>(s.marker_m),
                                         GetDictionary(s.dictionary));
}

bool IsGrid(MarkerKind k) {
  return k == MarkerKind::kChessboard || k == MarkerKind::kCirclesSymmetric || k == MarkerKind::kCirclesAsymmetric;
}

}  // namespace

std::string ToString(MarkerKind k) {
  switch (k) {
    case MarkerKind::kCharuco:
      return "charuco";
    case MarkerKind::kChessboard:
      return "chessboard";
    case MarkerKind::kCirclesSymmetric:
      return "circles_symmetric";
    case MarkerKind::kCirclesAsymmetric:
      return "circles_asymmetric";
    case MarkerKind::kAruco:
      return "aruco";
    case MarkerKind::kAprilTag:
      return "apriltag";
  }
  return "?";
}

MarkerKind MarkerKindFromString(const std::string& s, const std::string& where) {
  for (MarkerKind k : {MarkerKind::kCharuco, MarkerKind::kChessboard, MarkerKind::kCirclesSymmetric,
                       MarkerKind::kCirclesAsymmetric, MarkerKind::kAruco, MarkerKind::kAprilTag})
    if (ToString(k) == s) return k;
  throw InputError(where + ": unknown marker kind \"" + s +
                   "\" (charuco, chessboard, circles_symmetric, circles_asymmetric, aruco, apriltag)");
}

bool IsMarkerDictionary(const std::string& name) { return Dictionaries().count(name) > 0; }

void MarkerSpec::Check(const std::string& where) const {
  if (!(square_m > 0) || !std::isfinite(square_m)) throw InputError(where + ": square_m must be positive");
  if (kind == MarkerKind::kCharuco) {
    if (cols < 2 || rows < 2) throw InputError(where + ": a ChArUco board needs at least 2x2 squares");
    if (!(marker_m > 0 && marker_m < square_m)) throw InputError(where + ": marker_m must be in (0, square_m)");
    GetDictionary(dictionary);
  } else if (IsGrid(kind)) {
    if (cols < 2 || rows < 2) throw InputError(where + ": a grid needs at least 2x2 corners or circles");
  } else {
    if (kind == MarkerKind::kAprilTag && dictionary.rfind("DICT_APRILTAG", 0) != 0)
      throw InputError(where + ": an AprilTag needs a DICT_APRILTAG_* dictionary, not " + dictionary);
    GetDictionary(dictionary);
  }
}

int MarkerSpec::NumCorners() const {
  if (kind == MarkerKind::kCharuco) return (cols - 1) * (rows - 1);
  if (IsGrid(kind)) return cols * rows;
  return 4;
}

std::vector<int> MarkerSpec::CornerIds() const {
  std::vector<int> ids(NumCorners());
  for (int i = 0; i < NumCorners(); ++i) ids[i] = i;
  return ids;
}

Eigen::Vector3d MarkerSpec::CornerInMarker(int id) const {
  if (id < 0 || id >= NumCorners())
    throw InputError("marker: corner id " + std::to_string(id) + " is outside 0.." + std::to_string(NumCorners() - 1));
  switch (kind) {
    case MarkerKind::kCharuco: {
      const int x = id % (cols - 1) + 1, y = id / (cols - 1) + 1;
      return {x * square_m, y * square_m, 0};
    }
    case MarkerKind::kChessboard:
    case MarkerKind::kCirclesSymmetric:
      return {(id % cols) * square_m, (id / cols) * square_m, 0};
    case MarkerKind::kCirclesAsymmetric: {
      const int i = id % cols, j = id / cols;
      return {(2 * i + j % 2) * square_m, j * square_m, 0};
    }
    case MarkerKind::kAruco:
    case MarkerKind::kAprilTag: {
      const double h = square_m / 2;
      const double xs[4] = {-h, h, h, -h}, ys[4] = {-h, -h, h, h};
      return {xs[id], ys[id], 0};
    }
  }
  return {};
}

Eigen::Vector2d UndistortPixel(const CameraFile& camera, const Eigen::Vector2d& px) {
  std::vector<cv::Point2d> in{{px.x(), px.y()}}, out;
  cv::undistortPoints(in, out, camera.K(), camera.D(), cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 50, 1e-12));
  return {out[0].x, out[0].y};
}

CornerObservation DetectMarker(const cv::Mat& image, const MarkerSpec& spec, const CameraFile& camera) {
  spec.Check();
  if (image.empty()) throw InputError("marker detection: empty image");
  cv::Mat grey;
  if (image.channels() == 3)
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  else if (image.channels() == 4)
    cv::cvtColor(image, grey, cv::COLOR_BGRA2GRAY);
  else
    grey = image;
  if (grey.depth() != CV_8U) grey.convertTo(grey, CV_8U);
  CornerObservation obs;
  std::vector<cv::Point2f> pts;
  switch (spec.kind) {
    case MarkerKind::kChessboard: {
      const cv::Size size(spec.cols, spec.rows);
      bool found = cv::findChessboardCorners(
          grey, size, pts, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK);
      if (!found)
        found = cv::findChessboardCornersSB(grey, size, pts, cv::CALIB_CB_EXHAUSTIVE | cv::CALIB_CB_ACCURACY);
      else
        cv::cornerSubPix(grey, pts, cv::Size(5, 5), cv::Size(-1, -1),
                         cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 0.001));
      if (!found) return obs;
      break;
    }
    case MarkerKind::kCirclesSymmetric:
    case MarkerKind::kCirclesAsymmetric: {
      const int flags =
          spec.kind == MarkerKind::kCirclesSymmetric ? cv::CALIB_CB_SYMMETRIC_GRID : cv::CALIB_CB_ASYMMETRIC_GRID;
      cv::SimpleBlobDetector::Params bp;
      bp.maxArea = static_cast<float>(grey.total()) / 20.0f;
      bp.minArea = 15;
      const cv::Ptr<cv::FeatureDetector> blobs = cv::SimpleBlobDetector::create(bp);
      if (!cv::findCirclesGrid(grey, cv::Size(spec.cols, spec.rows), pts, flags, blobs)) {
        cv::Mat inv = 255 - grey;  // white circles on black
        if (!cv::findCirclesGrid(inv, cv::Size(spec.cols, spec.rows), pts, flags, blobs)) return obs;
      }
      break;
    }
    case MarkerKind::kCharuco: {
      const auto board = MakeCharuco(spec);
      std::vector<std::vector<cv::Point2f>> corners, rejected;
      std::vector<int> ids;
      auto params = cv::aruco::DetectorParameters::create();
      cv::aruco::detectMarkers(grey, board->dictionary, corners, ids, params, rejected);
      if (ids.empty()) return obs;
      cv::aruco::refineDetectedMarkers(grey, board, corners, ids, rejected, camera.K(), camera.D());
      std::vector<cv::Point2f> ch;
      std::vector<int> ch_ids;
      cv::aruco::interpolateCornersCharuco(corners, ids, grey, board, ch, ch_ids, camera.K(), camera.D(), 1);
      for (size_t i = 0; i < ch.size(); ++i) {
        obs.ids.push_back(ch_ids[i]);
        obs.pixels.emplace_back(ch[i].x, ch[i].y);
      }
      return obs;
    }
    case MarkerKind::kAruco:
    case MarkerKind::kAprilTag: {
      std::vector<std::vector<cv::Point2f>> corners, rejected;
      std::vector<int> ids;
      auto params = cv::aruco::DetectorParameters::create();
      params->cornerRefinementMethod =
          spec.kind == MarkerKind::kAprilTag ? cv::aruco::CORNER_REFINE_APRILTAG : cv::aruco::CORNER_REFINE_SUBPIX;
      cv::aruco::detectMarkers(grey, GetDictionary(spec.dictionary), corners, ids, params, rejected);
      for (size_t i = 0; i < ids.size(); ++i) {
        if (spec.marker_id >= 0 && ids[i] != spec.marker_id) continue;
        if (spec.kind == MarkerKind::kAprilTag) {
          // AprilTag refinement leaves the corners a little rough; a sub-pixel pass on the corner itself.
          cv::cornerSubPix(grey, corners[i], cv::Size(3, 3), cv::Size(-1, -1),
                           cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.01));
        }
        for (int c = 0; c < 4; ++c) {
          obs.ids.push_back(c);
          obs.pixels.emplace_back(corners[i][c].x, corners[i][c].y);
        }
        break;
      }
      return obs;
    }
  }
  for (size_t i = 0; i < pts.size(); ++i) {
    obs.ids.push_back(static_cast<int>(i));
    obs.pixels.emplace_back(pts[i].x, pts[i].y);
  }
  return obs;
}

std::optional<Eigen::Isometry3d> EstimateCameraFromMarker(const CornerObservation& obs, const MarkerSpec& spec,
                                                          const CameraFile& camera) {
  if (obs.size() < 4) return std::nullopt;
  std::vector<cv::Point3d> obj;
  std::vector<cv::Point2d> img;
  for (size_t i = 0; i < obs.size(); ++i) {
    const Eigen::Vector3d p = spec.CornerInMarker(obs.ids[i]);
    obj.emplace_back(p.x(), p.y(), p.z());
    img.emplace_back(obs.pixels[i].x(), obs.pixels[i].y());
  }
  cv::Mat rvec, tvec;
  bool ok = false;
  try {
    // IPPE for the planar start (both of its solutions tried inside), then the iterative refinement.
    ok = cv::solvePnP(obj, img, camera.K(), camera.D(), rvec, tvec, false, cv::SOLVEPNP_IPPE);
    if (ok) ok = cv::solvePnP(obj, img, camera.K(), camera.D(), rvec, tvec, true, cv::SOLVEPNP_ITERATIVE);
  } catch (const cv::Exception&) {
    return std::nullopt;
  }
  if (!ok) return std::nullopt;
  cv::Mat r;
  cv::Rodrigues(rvec, r);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) t.linear()(a, b) = r.at<double>(a, b);
    t.translation()[a] = tvec.at<double>(a);
  }
  if (!t.matrix().allFinite() || t.translation().z() <= 0) return std::nullopt;
  return t;
}

CornerPoints3d CornersFromDepth(const CornerObservation& obs, const cv::Mat& depth_m, const CameraFile& camera,
                                int window_px) {
  if (depth_m.type() != CV_32F) throw InputError("corners from depth: the depth image must be CV_32F metres");
  CornerPoints3d out;
  for (size_t i = 0; i < obs.size(); ++i) {
    const int u = static_cast<int>(std::lround(obs.pixels[i].x())),
              v = static_cast<int>(std::lround(obs.pixels[i].y()));
    std::vector<float> vals;
    for (int dv = -window_px; dv <= window_px; ++dv)
      for (int du = -window_px; du <= window_px; ++du) {
        const int x = u + du, y = v + dv;
        if (x < 0 || y < 0 || x >= depth_m.cols || y >= depth_m.rows) continue;
        const float z = depth_m.at<float>(y, x);
        if (z > 0 && std::isfinite(z)) vals.push_back(z);
      }
    if (vals.size() < 3) continue;
    std::nth_element(vals.begin(), vals.begin() + vals.size() / 2, vals.end());
    const double z = vals[vals.size() / 2];
    const Eigen::Vector2d n = UndistortPixel(camera, obs.pixels[i]);
    out.ids.push_back(obs.ids[i]);
    out.p_in_camera.emplace_back(n.x() * z, n.y() * z, z);
  }
  return out;
}

TargetImage RenderTarget(const MarkerSpec& spec, double px_per_m) {
  spec.Check();
  TargetImage out;
  const int margin = static_cast<int>(std::lround(spec.square_m * px_per_m));
  auto to_px = [&](double m) { return m * px_per_m + margin; };
  if (spec.kind == MarkerKind::kCharuco) {
    const auto board = MakeCharuco(spec);
    const int w = static_cast<int>(std::lround(spec.cols * spec.square_m * px_per_m));
    const int h = static_cast<int>(std::lround(spec.rows * spec.square_m * px_per_m));
    cv::Mat inner;
    board->draw(cv::Size(w, h), inner, 0, 1);
    out.image = cv::Mat(h + 2 * margin, w + 2 * margin, CV_8U, cv::Scalar(255));
    inner.copyTo(out.image(cv::Rect(margin, margin, w, h)));
    // The drawing fills the inner image exactly (square pixels, edges between pixel rows: -0.5). Whether OpenCV's
    // drawing runs the board's y down or up the image is read back from a detection of the flat drawing; the
    // mapping itself is exact geometry.
    CameraFile flat;
    flat.intrinsics = {px_per_m, px_per_m, 0, 0, out.image.cols, out.image.rows};
    const CornerObservation obs = DetectMarker(out.image, spec, flat);
    if (obs.size() < 2) throw InputError("render target: the drawn ChArUco board could not be read back");
    const double s = px_per_m, m0 = margin - 0.5;
    Eigen::Matrix3d down, up;
    down << s, 0, m0, 0, s, m0, 0, 0, 1;
    up << s, 0, m0, 0, -s, m0 + h, 0, 0, 1;
    double err_down = 0, err_up = 0;
    for (size_t i = 0; i < obs.size(); ++i) {
      const Eigen::Vector3d p = spec.CornerInMarker(obs.ids[i]);
      const Eigen::Vector3d q(p.x(), p.y(), 1);
      err_down += ((down * q).hnormalized() - obs.pixels[i]).norm();
      err_up += ((up * q).hnormalized() - obs.pixels[i]).norm();
    }
    out.image_from_marker = err_down <= err_up ? down : up;
    return out;
  }
  double w_m = 0, h_m = 0, x0 = 0, y0 = 0;
  if (spec.kind == MarkerKind::kChessboard) {
    w_m = (spec.cols + 1) * spec.square_m;
    h_m = (spec.rows + 1) * spec.square_m;
    x0 = y0 = -spec.square_m;
  } else if (spec.kind == MarkerKind::kCirclesSymmetric) {
    w_m = (spec.cols + 1) * spec.square_m;
    h_m = (spec.rows + 1) * spec.square_m;
    x0 = y0 = -spec.square_m;
  } else if (spec.kind == MarkerKind::kCirclesAsymmetric) {
    w_m = (2 * spec.cols + 1) * spec.square_m;
    h_m = (spec.rows + 1) * spec.square_m;
    x0 = y0 = -spec.square_m;
  } else {
    w_m = h_m = spec.square_m * 1.5;
    x0 = y0 = -0.75 * spec.square_m;
  }
  out.image = cv::Mat(static_cast<int>(std::lround(h_m * px_per_m)) + 2 * margin,
                      static_cast<int>(std::lround(w_m * px_per_m)) + 2 * margin, CV_8U, cv::Scalar(255));
  auto px = [&](double xm, double ym) { return cv::Point2d(to_px(xm - x0), to_px(ym - y0)); };
  if (spec.kind == MarkerKind::kChessboard) {
    for (int j = -1; j < spec.rows; ++j)
      for (int i = -1; i < spec.cols; ++i)
        if (((i + j) % 2 + 2) % 2 == 0) {
          const cv::Point2d a = px(i * spec.square_m, j * spec.square_m),
                            b = px((i + 1) * spec.square_m, (j + 1) * spec.square_m);
          cv::rectangle(out.image,
                        cv::Rect(cv::Point(static_cast<int>(std::lround(a.x)), static_cast<int>(std::lround(a.y))),
                                 cv::Point(static_cast<int>(std::lround(b.x)), static_cast<int>(std::lround(b.y)))),
                        cv::Scalar(0), cv::FILLED);
        }
  } else if (spec.kind == MarkerKind::kCirclesSymmetric || spec.kind == MarkerKind::kCirclesAsymmetric) {
    const double radius = 0.3 * spec.square_m * px_per_m;
    for (int id = 0; id < spec.NumCorners(); ++id) {
      const Eigen::Vector3d p = spec.CornerInMarker(id);
      const int shift = 4;
      const cv::Point2d c = px(p.x(), p.y());
      cv::circle(out.image, cv::Point(static_cast<int>(c.x * 16), static_cast<int>(c.y * 16)),
                 static_cast<int>(radius * 16), cv::Scalar(0), cv::FILLED, cv::LINE_AA, shift);
    }
  } else {
    cv::Mat tag;
    const int side = static_cast<int>(std::lround(spec.square_m * px_per_m));
    cv::aruco::drawMarker(GetDictionary(spec.dictionary), std::max(spec.marker_id, 0), side, tag, 1);
    const cv::Point2d tl = px(-spec.square_m / 2, -spec.square_m / 2);
    tag.copyTo(
        out.image(cv::Rect(static_cast<int>(std::lround(tl.x)), static_cast<int>(std::lround(tl.y)), side, side)));
  }
  // Filled squares and tags cover whole pixels: an edge at pixel index a lies at a - 0.5 in pixel-centre
  // coordinates. Circles are drawn about their exact (sub-pixel) centres.
  const bool circles = spec.kind == MarkerKind::kCirclesSymmetric || spec.kind == MarkerKind::kCirclesAsymmetric;
  const double half = circles ? 0.0 : -0.5;
  out.image_from_marker << px_per_m, 0, margin - x0 * px_per_m + half, 0, px_per_m, margin - y0 * px_per_m + half, 0, 0,
      1;
  return out;
}

}  // namespace grasp::calibrate
