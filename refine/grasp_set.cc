// The grasp set (grasp_set.h).
#include <grasp/refine/grasp_set.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include <grasp/core/io_util.h>
#include <grasp/core/math.h>
#include <grasp/detect/grasp_rect.h>
#include <grasp/refine/refine_internal.h>
#include <grasp/refine/refiner.h>

namespace grasp::refine {

using namespace detail;

void GraspSetOptions::Check() const {
  const auto positive = [](double v, const char* name) {
    if (!(v > 0) || !std::isfinite(v)) throw InputError(std::string("grasp set: ") + name + " must be positive");
  };
  positive(cell_m, "cell_m");
  positive(line_step_m, "line_step_m");
  positive(angle_step_deg, "angle_step_deg");
  positive(neighbourhood_sigmas, "neighbourhood_sigmas");
  if (!(wide_sigmas >= 0) || !std::isfinite(wide_sigmas)) throw InputError("grasp set: wide_sigmas must be >= 0");
  if (!(climb_sigmas >= 0) || !std::isfinite(climb_sigmas)) throw InputError("grasp set: climb_sigmas must be >= 0");
  positive(face_join_m, "face_join_m");
  positive(standoff_m, "standoff_m");
  positive(clearance_full_mm, "clearance_full_mm");
  positive(centring_full_mm, "centring_full_mm");
  positive(room_full_mm, "room_full_mm");
  positive(max_object_m2, "max_object_m2");
  positive(max_slope, "max_slope");
  if (!(split_depth_m >= 0 && split_depth_m <= 0.05))
    throw InputError("grasp set: split_depth_m must be in [0, 0.05] m");
  if (cell_m > 0.02 || line_step_m > 0.02) throw InputError("grasp set: cell_m and line_step_m must be at most 0.02 m");
  if (angle_step_deg > 45) throw InputError("grasp set: angle_step_deg must be at most 45");
  if (max_climb < 0 || max_climb > 1000) throw InputError("grasp set: max_climb must be in [0, 1000]");
  for (double w : {w_margin, w_clearance, w_centring, w_room, w_angle, w_centroid})
    if (!(w >= 0) || !std::isfinite(w)) throw InputError("grasp set: the score's weights must be non-negative");
}

namespace {

// What the set's grasps depend on besides the scene: a change rebuilds.
std::string OptionsKey(const RefineOptions& o) {
  std::ostringstream s;
  s.precision(17);
  const GripperModel& g = o.gripper;
  const GraspSetOptions& t = o.set;
  s << o.friction_mu << ' ' << g.max_opening_m << ' ' << g.finger_width_m << ' ' << g.plate_size_m << ' '
    << g.finger_length_m << ' ' << g.clearance_m << ' ' << g.finger_depth_m << ' ' << o.normal_window_m << ' '
    << o.normal_samples << ' ' << o.edge_samples << ' ' << t.cell_m << ' ' << t.line_step_m << ' ' << t.angle_step_deg
    << ' ' << t.face_join_m << ' ' << t.clearance_full_mm << ' ' << t.centring_full_mm << ' ' << t.room_full_mm << ' '
    << t.w_margin << ' ' << t.w_clearance << ' ' << t.w_centring << ' ' << t.w_room << ' ' << t.w_angle << ' '
    << t.w_centroid << ' ' << t.max_object_m2 << ' ' << t.standoff_m << ' ' << t.max_slope << ' ' << t.split_depth_m;
  return s.str();
}

double Clamp01(double v) { return std::clamp(v, 0.0, 1.0); }

// Objects that touch (two cans side by side, a box against a bottle) are one component of the mask. A component is
// eroded by discs of growing radius until it falls into two or more cores (each at least kMinCoreCells); the split
// is kept when every core survives `persist` cells more of erosion: the neck between them is that much thinner than
// each part (the distance transform's saddle is lower than its peaks, a watershed's criterion), which a long box,
// whose middle erodes evenly, never is. The cells then go to their nearest core, and the cells next to another core
// become the border (mask 0, two cells wide, so that components and the runs across them part).
constexpr int kMinCoreCells = 12;
void SplitTouching(cv::Mat& inside, int persist, int max_radius) {
  if (persist < 1) return;
  cv::Mat comp, stats, centroids;
  const int n = cv::connectedComponentsWithStats(inside, comp, stats, centroids, 8, CV_32S);
  const auto disc = [](int r) { return cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * r + 1, 2 * r + 1}); };
  for (int k = 1; k < n; ++k) {
    if (stats.at<int>(k, cv::CC_STAT_AREA) < 4 * kMinCoreCells) continue;
    const int pad = 1;
    cv::Rect bb(stats.at<int>(k, cv::CC_STAT_LEFT) - pad, stats.at<int>(k, cv::CC_STAT_TOP) - pad,
                stats.at<int>(k, cv::CC_STAT_WIDTH) + 2 * pad, stats.at<int>(k, cv::CC_STAT_HEIGHT) + 2 * pad);
    bb &= cv::Rect(0, 0, inside.cols, inside.rows);
    const cv::Mat mask = comp(bb) == k;
    cv::Mat cores;
    int n_cores = 0;
    for (int r = 1; r <= max_radius; ++r) {
      cv::Mat eroded, labels, st, ce;
      cv::erode(mask, eroded, disc(r), {-1, -1}, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
      if (cv::countNonZero(eroded) == 0) break;
      const int m = cv::connectedComponentsWithStats(eroded, labels, st, ce, 8, CV_32S);
      std::vector<int> big;
      for (int j = 1; j < m; ++j)
        if (st.at<int>(j, cv::CC_STAT_AREA) >= kMinCoreCells) big.push_back(j);
      if (big.size() < 2) continue;
      cv::Mat deeper;
      cv::erode(mask, deeper, disc(r + persist), {-1, -1}, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
      bool all_persist = true;
      for (int j : big) all_persist = all_persist && cv::countNonZero(deeper & (labels == j)) > 0;
      if (!all_persist) continue;
      cores = cv::Mat::zeros(mask.size(), CV_32S);
      for (int j : big) cores.setTo(++n_cores, labels == j);
      break;
    }
    if (n_cores < 2) continue;
    // Nearest core of every cell (distanceTransform labels the zero pixels of its input, in scan order).
    cv::Mat not_core = cores == 0, dist, nearest;
    cv::distanceTransform(not_core, dist, nearest, cv::DIST_L2, cv::DIST_MASK_5, cv::DIST_LABEL_PIXEL);
    std::vector<int> core_of(static_cast<size_t>(mask.total()) + 1, 0);
    for (int r = 0; r < mask.rows; ++r)
      for (int c = 0; c < mask.cols; ++c)
        if (const int j = cores.at<int>(r, c)) core_of[nearest.at<int>(r, c)] = j;
    cv::Mat owner(mask.size(), CV_32S, cv::Scalar(0));
    for (int r = 0; r < mask.rows; ++r)
      for (int c = 0; c < mask.cols; ++c)
        if (mask.at<uint8_t>(r, c)) owner.at<int>(r, c) = core_of[nearest.at<int>(r, c)];
    cv::Mat out = inside(bb);
    for (int r = 0; r < mask.rows; ++r)
      for (int c = 0; c < mask.cols; ++c) {
        const int o = owner.at<int>(r, c);
        if (o <= 0) continue;
        bool border = false;
        for (int dr = -1; dr <= 1 && !border; ++dr)
          for (int dc = -1; dc <= 1 && !border; ++dc) {
            const int rr = r + dr, cc = c + dc;
            if (rr < 0 || cc < 0 || rr >= mask.rows || cc >= mask.cols) continue;
            const int p = owner.at<int>(rr, cc);
            border = p > 0 && p != o;
          }
        if (border) out.at<uint8_t>(r, c) = 0;
      }
  }
}

}  // namespace

struct GraspSet::State {
  std::string key;
  double cell = 0, x0 = 0, y0 = 0;
  int rows = 0, cols = 0;
  cv::Mat labels;                                             // CV_32S over the coarse grid, 0: no object
  std::vector<GraspSetObject> objects;                        // index label - 1
  std::vector<std::vector<std::pair<double, double>>> cells;  // per object: its cells' centres
  std::map<int, std::vector<GraspSetMember>> members;         // per object, once built
  double build_ms = 0;
};

namespace {
struct Timer {
  double* ms;
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
  ~Timer() { *ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count(); }
};
}  // namespace

double GraspSet::BuildMs() {
  std::lock_guard<std::mutex> lock(mutex_);
  return state_ ? state_->build_ms : 0.0;
}

void GraspSet::Ensure(const PreparedScene& scene, const RefineOptions& opt) {
  const std::string key = OptionsKey(opt);
  if (state_ && state_->key == key) return;
  opt.set.Check();
  auto st = std::make_shared<State>();
  st->key = key;
  const Timer timer{&st->build_ms};
  const HeightMap& map = *scene.map;
  st->cell = opt.set.cell_m;
  st->x0 = map.x0;
  st->y0 = map.y0;
  st->cols = std::max(1, static_cast<int>(std::floor((map.cols - 1) * map.res / st->cell)) + 1);
  st->rows = std::max(1, static_cast<int>(std::floor((map.rows - 1) * map.res / st->cell)) + 1);
  cv::Mat inside(st->rows, st->cols, CV_8U, cv::Scalar(0));
  cv::Mat height(st->rows, st->cols, CV_32F);
  for (int r = 0; r < st->rows; ++r) {
    const double Y = st->y0 + r * st->cell;
    const int fr = std::clamp(static_cast<int>(std::lround((Y - map.y0) / map.res)), 0, map.rows - 1);
    for (int c = 0; c < st->cols; ++c) {
      const double X = st->x0 + c * st->cell;
      const int fc = std::clamp(static_cast<int>(std::lround((X - map.x0) / map.res)), 0, map.cols - 1);
      const size_t i = static_cast<size_t>(fr) * map.cols + fc;
      if (map.sdf[i] < 0) inside.at<uint8_t>(r, c) = 1;
      height.at<float>(r, c) = static_cast<float>(map.height[i]);
    }
  }
  // Objects that touch are cut apart where the surface is steep (a box's side against the can beside it): cells
  // whose height changes by more than max_slope per metre to a neighbour are no object's top.
  for (int r = 1; r + 1 < st->rows; ++r)
    for (int c = 1; c + 1 < st->cols; ++c) {
      const float h = height.at<float>(r, c);
      const float d = std::max({std::fabs(height.at<float>(r + 1, c) - h), std::fabs(height.at<float>(r - 1, c) - h),
                                std::fabs(height.at<float>(r, c + 1) - h), std::fabs(height.at<float>(r, c - 1) - h)});
      if (d > opt.set.max_slope * st->cell) inside.at<uint8_t>(r, c) = 0;
    }
  if (opt.set.split_depth_m > 0)
    SplitTouching(inside, std::max(1, static_cast<int>(std::lround(opt.set.split_depth_m / st->cell))),
                  static_cast<int>(std::ceil(0.5 * opt.gripper.max_opening_m / st->cell)) + 4);
  cv::Mat stats, centroids;
  const int n = cv::connectedComponentsWithStats(inside, st->labels, stats, centroids, 8, CV_32S);
  st->objects.resize(std::max(0, n - 1));
  st->cells.resize(st->objects.size());
  for (int k = 1; k < n; ++k) {
    GraspSetObject& o = st->objects[k - 1];
    o.label = k;
    o.cells = stats.at<int>(k, cv::CC_STAT_AREA);
    o.area_m2 = o.cells * st->cell * st->cell;
    o.too_large = o.area_m2 > opt.set.max_object_m2;
    o.box[0] = st->x0 + stats.at<int>(k, cv::CC_STAT_LEFT) * st->cell;
    o.box[1] = st->y0 + stats.at<int>(k, cv::CC_STAT_TOP) * st->cell;
    o.box[2] = o.box[0] + (stats.at<int>(k, cv::CC_STAT_WIDTH) - 1) * st->cell;
    o.box[3] = o.box[1] + (stats.at<int>(k, cv::CC_STAT_HEIGHT) - 1) * st->cell;
    o.centroid[0] = st->x0 + centroids.at<double>(k, 0) * st->cell;
    o.centroid[1] = st->y0 + centroids.at<double>(k, 1) * st->cell;
  }
  for (int r = 0; r < st->rows; ++r)
    for (int c = 0; c < st->cols; ++c)
      if (const int l = st->labels.at<int>(r, c); l > 0 && !st->objects[l - 1].too_large) {
        GraspSetObject& o = st->objects[l - 1];
        const double X = st->x0 + c * st->cell, Y = st->y0 + r * st->cell;
        st->cells[l - 1].push_back({X, Y});
        o.radius_m = std::max(o.radius_m, std::hypot(X - o.centroid[0], Y - o.centroid[1]));
      }
  state_ = std::move(st);
}

const std::vector<GraspSetMember>& GraspSet::BuildObject(const PreparedScene& scene, const RefineOptions& opt,
                                                         int object) {
  State& st = *state_;
  if (const auto it = st.members.find(object); it != st.members.end()) return it->second;
  std::vector<GraspSetMember>& out = st.members[object];
  const Timer timer{&st.build_ms};
  const GraspSetObject& obj = st.objects[object - 1];
  if (obj.too_large) return out;
  const GraspSetOptions& so = opt.set;
  const HeightMap& map = *scene.map;
  const std::vector<std::pair<double, double>>& cells = st.cells[object - 1];
  const int n_dir = std::max(1, static_cast<int>(std::lround(180.0 / so.angle_step_deg)));
  const double max_run = opt.gripper.max_opening_m - 2 * opt.gripper.clearance_m + 2 * st.cell;
  const double s_max = MaxHalfOpening(opt);
  const double cone = std::atan(opt.friction_mu) / kDeg;
  // One entry per (direction, line, run) that holds, with its line index and the contacts' middle along the axis.
  struct Entry {
    GraspSetMember m;
    int line = 0;
    double along = 0;  // the centre's coordinate along the closing axis
  };
  std::vector<std::vector<Entry>> per_dir(n_dir);
  // Directions in parallel: each fills its own list, read-only on the map, so the set is the same on any number of
  // threads.
  cv::parallel_for_(cv::Range(0, n_dir), [&](const cv::Range& dirs) {
    for (int d = dirs.start; d < dirs.end; ++d) {
      const double phi = d * kPi / n_dir;
      const double ux = std::cos(phi), uy = std::sin(phi), vx = -uy, vy = ux;
      std::map<int, std::vector<double>> lines;  // line index -> the cells' coordinates along u
      for (const auto& [X, Y] : cells)
        lines[static_cast<int>(std::lround((X * vx + Y * vy) / so.line_step_m))].push_back(X * ux + Y * uy);
      for (auto& [li, along] : lines) {
        std::sort(along.begin(), along.end());
        const double t = li * so.line_step_m;
        size_t a = 0;
        while (a < along.size()) {
          size_t b = a;
          while (b + 1 < along.size() && along[b + 1] - along[b] <= 2.5 * st.cell) ++b;
          const double lo = along[a] - 0.5 * st.cell, hi = along[b] + 0.5 * st.cell;
          a = b + 1;
          if (hi - lo > max_run) continue;
          const double mid = 0.5 * (lo + hi);
          double x[4] = {mid * ux + t * vx, mid * uy + t * vy, phi, 0.5 * (hi - lo)};
          if (!map.Contains(x[0], x[1], 0.01)) continue;
          CloseOntoObject(map, opt, x);
          // The plates, not the centre line, touch: each brought to the standoff from the outline over its width.
          // The standoff is not part of the opening the object needs: the polish closes it.
          if (!ClosePlates(map, opt, so.standoff_m, so.standoff_m, x, s_max + so.standoff_m)) continue;
          if (!FitsBetweenJaws(map, opt, x)) continue;
          const GraspQuality q = detail::EvaluateGrasp(scene, x, opt, true);
          Entry e;
          std::copy(x, x + 4, e.m.x);
          e.m.quality = q;
          e.m.object = object;
          e.m.margin_deg = cone - q.antipodal_angle_deg;
          e.m.room_mm = 1000 * (s_max - x[3]);
          e.line = li;
          e.along = x[0] * ux + x[1] * uy;
          per_dir[d].push_back(e);
        }
      }
    }
  });
  // Centring along the face and support across directions, then the score.
  for (int d = 0; d < n_dir; ++d) {
    std::vector<Entry>& es = per_dir[d];
    std::map<int, std::vector<const Entry*>> by_line;
    for (const Entry& e : es) by_line[e.line].push_back(&e);
    // A neighbouring line holds when it has an entry on the same face of the same kind: in force closure for a
    // grasp in force closure, feasible for the others.
    const auto holds_at = [&](int line, double along, bool force_closure) {
      const auto it = by_line.find(line);
      if (it == by_line.end()) return false;
      for (const Entry* o : it->second)
        if (std::fabs(o->along - along) <= so.face_join_m && (o->m.quality.force_closure || !force_closure))
          return true;
      return false;
    };
    for (Entry& e : es) {
      int reach[2] = {0, 0};
      for (int side = 0; side < 2; ++side) {
        const int dir = side == 0 ? 1 : -1;
        int gap = 0;
        for (int k = 1; k < 200; ++k) {
          if (holds_at(e.line + dir * k, e.along, e.m.quality.force_closure)) {
            reach[side] = k;
            gap = 0;
          } else if (++gap > 1) {
            break;
          }
        }
      }
      e.m.centring_mm = 1000 * so.line_step_m * std::min(reach[0], reach[1]);
      e.m.centring =
          e.m.centring_mm / std::max(1000 * so.line_step_m * std::max(reach[0], reach[1]), so.centring_full_mm);
    }
  }
  for (int d = 0; d < n_dir; ++d)
    for (Entry& e : per_dir[d]) {
      // The same grasp's line at the neighbouring directions: a set entry there whose centre is within a line step
      // and face_join_m of this one's.
      int support = 0;
      for (int dd : {d + 1, d - 1 + n_dir}) {
        const std::vector<Entry>& other = per_dir[dd % n_dir];
        support += std::any_of(other.begin(), other.end(), [&](const Entry& o) {
          return (o.m.quality.force_closure || !e.m.quality.force_closure) &&
                 std::hypot(o.m.x[0] - e.m.x[0], o.m.x[1] - e.m.x[1]) <= std::max(so.line_step_m, so.face_join_m);
        });
      }
      e.m.angle_support = support / 2.0;
      const double radius = std::max(obj.radius_m, st.cell);
      e.m.centroid = 1 - Clamp01(std::hypot(e.m.x[0] - obj.centroid[0], e.m.x[1] - obj.centroid[1]) / radius);
      e.m.score =
          so.w_margin * Clamp01(e.m.margin_deg / cone) +
          so.w_clearance *
              (std::isnan(e.m.quality.clearance_mm) ? 0.0 : Clamp01(e.m.quality.clearance_mm / so.clearance_full_mm)) +
          so.w_centring * Clamp01(e.m.centring) + so.w_room * Clamp01(e.m.room_mm / so.room_full_mm) +
          so.w_angle * e.m.angle_support + so.w_centroid * e.m.centroid;
      out.push_back(e.m);
    }
  return out;
}

std::optional<GraspSetMember> GraspSet::BestNear(const PreparedScene& scene, const RefineOptions& opt,
                                                 const double* start, double radius_m, double angle_rad) {
  std::lock_guard<std::mutex> lock(mutex_);
  Ensure(scene, opt);
  const State& st = *state_;
  // The objects whose box, grown by the radius, holds the start.
  const double reach = std::max(radius_m, radius_m * opt.set.wide_sigmas / opt.set.neighbourhood_sigmas);
  std::vector<int> near;
  for (const GraspSetObject& o : st.objects)
    if (!o.too_large && start[0] >= o.box[0] - reach && start[0] <= o.box[2] + reach && start[1] >= o.box[1] - reach &&
        start[1] <= o.box[3] + reach)
      near.push_back(o.label);
  const auto in_neighbourhood = [&](const GraspSetMember& m, const double* c) {
    return std::hypot(m.x[0] - c[0], m.x[1] - c[1]) <= radius_m && AngleDiffModPi(m.x[2], c[2]) <= angle_rad;
  };
  // Grasps in force closure before the others, then by score; ties go to the first (the set's order is fixed).
  const auto better = [](const GraspSetMember& a, const GraspSetMember* b) {
    return !b || (a.quality.force_closure != b->quality.force_closure ? a.quality.force_closure : a.score > b->score);
  };
  const auto best_of = [&](const std::vector<GraspSetMember>& ms, const double* c, const GraspSetMember* best) {
    for (const GraspSetMember& m : ms)
      if (in_neighbourhood(m, c) && better(m, best)) best = &m;
    return best;
  };
  const GraspSetMember* best = nullptr;
  for (int l : near) best = best_of(BuildObject(scene, opt, l), start, best);
  if ((!best || !best->quality.force_closure) && opt.set.wide_sigmas > 0) {
    // Nothing in force closure near the candidate's own angle: the best within the wide radius at any angle, when
    // it is in force closure or nothing was near.
    const double wide_m = radius_m * opt.set.wide_sigmas / opt.set.neighbourhood_sigmas;
    const GraspSetMember* wide = nullptr;
    for (int l : near)
      for (const GraspSetMember& m : state_->members.at(l))
        if (std::hypot(m.x[0] - start[0], m.x[1] - start[1]) <= wide_m && better(m, wide)) wide = &m;
    if (wide && (!best || wide->quality.force_closure)) best = wide;
  }
  if (!best) return std::nullopt;
  const std::vector<GraspSetMember>& same = state_->members.at(best->object);
  // The climb moves along the object, not around it: its grasps stay within the neighbourhood's angle of the
  // grasp it started from (on a cylinder every angle holds alike, and small differences would turn it anywhere).
  const double heading = best->x[2];
  for (int k = 0; k < opt.set.max_climb; ++k) {
    const GraspSetMember* next = best;
    for (const GraspSetMember& m : same)
      if (in_neighbourhood(m, best->x) && AngleDiffModPi(m.x[2], heading) <= angle_rad &&
          std::hypot(m.x[0] - start[0], m.x[1] - start[1]) <=
              opt.set.climb_sigmas / opt.set.neighbourhood_sigmas * radius_m &&
          better(m, next))
        next = &m;
    if (next == best) break;
    best = next;
  }
  return *best;
}

std::vector<GraspSetObject> GraspSet::Objects(const PreparedScene& scene, const RefineOptions& opt) {
  std::lock_guard<std::mutex> lock(mutex_);
  Ensure(scene, opt);
  return state_->objects;
}

std::vector<GraspSetMember> GraspSet::Members(const PreparedScene& scene, const RefineOptions& opt, int object) {
  std::lock_guard<std::mutex> lock(mutex_);
  Ensure(scene, opt);
  if (object < 1 || object > static_cast<int>(state_->objects.size()))
    throw InputError("grasp set: no object " + std::to_string(object));
  return BuildObject(scene, opt, object);
}

}  // namespace grasp::refine
