// Residuals of the grasp refiner, each a templated functor for autodiff (the prior has a hand-written Jacobian).
//
// Parameters, one block of 4: (X, Y, phi, s) in the table frame of a HeightMap: the grasp centre (X, Y) on the
// table (metres), the closing axis u = (cos phi, sin phi), and the contacts' half separation s (metres). The
// contacts are p(side) = c + side s u for side = +1, -1; a jaw's plate runs along v = (-sin phi, cos phi).
// sdf is the signed distance to the object's outline (> 0 outside), n = grad sdf its outward normal, H the height.
#pragma once

#include <algorithm>
#include <cmath>

#include <ceres/ceres.h>

#include <grasp/core/gripper.h>
#include <grasp/core/math.h>
#include <grasp/refine/height_map.h>

namespace grasp::refine {

// Smooth stand-ins for max(0, x) and min over samples that autodiff can differentiate everywhere.
template <typename T>
T SoftHinge(const T& x, double sharpness) {  // ~ max(0, x), error below log(2) / sharpness
  using std::exp;
  using std::log;
  if (x * sharpness > 30.0) return x;
  // Far below the hinge log(1 + e) = e to double precision (and skips a logarithm); further down it is 0.
  if (x * sharpness < -40.0) return T(0.0) * x;
  if (x * sharpness < -30.0) return exp(x * sharpness) / sharpness;
  return log(T(1.0) + exp(x * sharpness)) / sharpness;
}

// (a) Depth edge. A jaw's plate touches the object where the object reaches furthest along the closing axis under
// it, so the smallest signed distance along the plate should be zero:
//   r = w(m) m / sigma_edge,   m = softmin_k sdf(c + side s u + t_k v),   t_k in [-plate/2, plate/2],
//   softmin_k x_k = -tau log( (1/K) sum_k exp(-x_k / tau) ),
//   w(m) = 1 for m >= 0 (the jaw rests outside: preferred), inside_weight for m < 0 (it would cut into the object).
// For a flat face every sample sits on the face; for a curved one the tangent point decides. A second residual
// keeps the touching point near the plate's middle, where the jaw grips without a torque:
//   r1 = t* / sigma_t,   t* = sum_k w_k t_k / sum_k w_k,   w_k = exp(-(sdf_k - min_j sdf_j) / tau),
// with sigma_t a quarter of the plate (on a flat face t* = 0 wherever the jaw sits).
struct JawEdgeResidual {
  static constexpr int kMaxSamples = 32;
  JawEdgeResidual(const HeightMap* map, double side, double plate_m, int samples, double sigma_m, double inside_weight)
      : map_(map),
        side_(side),
        plate_(plate_m),
        samples_(std::clamp(samples, 1, kMaxSamples)),
        sigma_(sigma_m),
        inside_weight_(inside_weight) {}

  template <typename T>
  bool operator()(const T* const x, T* r) const {
    using std::cos;
    using std::exp;
    using std::log;
    using std::sin;
    const T ux = cos(x[2]), uy = sin(x[2]);
    const T vx = -uy, vy = ux;
    const double tau = 0.0002;
    // Softmin, shifted by the smallest sample so that exp() never overflows.
    T d[kMaxSamples];
    T lo = T(1e9);
    for (int k = 0; k < samples_; ++k) {
      const double t = samples_ == 1 ? 0.0 : plate_ * (static_cast<double>(k) / (samples_ - 1) - 0.5);
      d[k] = map_->Sdf(T(x[0] + side_ * x[3] * ux + t * vx), T(x[1] + side_ * x[3] * uy + t * vy));
      if (d[k] < lo) lo = d[k];
    }
    T sum(0.0), sum_t(0.0);
    for (int k = 0; k < samples_; ++k) {
      const T w = exp(-(d[k] - lo) / tau);
      sum += w;
      sum_t += w * Plate(k);
    }
    const T m = lo - tau * log(sum / static_cast<double>(samples_));
    r[0] = (m < 0.0 ? inside_weight_ : 1.0) * m / sigma_;
    r[1] = (sum_t / sum) / (0.25 * plate_);
    return true;
  }

  double Plate(int k) const { return samples_ == 1 ? 0.0 : plate_ * (static_cast<double>(k) / (samples_ - 1) - 0.5); }

  // Where along the plate the jaw touches (t*, metres from the plate's middle), for reporting the contacts.
  double ContactOffset(const double* x) const {
    double r[2];
    (*this)(x, r);
    return r[1] * 0.25 * plate_;
  }

  static ceres::CostFunction* Create(const HeightMap* map, double side, double plate_m, int samples, double sigma_m,
                                     double inside_weight) {
    return new ceres::AutoDiffCostFunction<JawEdgeResidual, 2, 4>(
        new JawEdgeResidual(map, side, plate_m, samples, sigma_m, inside_weight));
  }

  const HeightMap* map_;
  double side_, plate_;
  int samples_;
  double sigma_, inside_weight_;
};

// (b) Antipodal. At contact p(side) the outward normal n should point along side u (the jaw pushes along -side u),
// so the two normals are anti-parallel and on the closing axis. A parallel jaw presses a patch, not a point: n is
// the mean of the outline's unit normals grad sdf / |grad sdf| at the plate's samples q_k = p(side) + t_k v,
// weighted by how closely each touches, w_k = exp(-(sdf_k - min_j sdf_j) / tau), so a flat face averages its
// whole patch (and the outline's pixel staircase averages out) while a curved one keeps its tangent point.
// Where the plate touches along a stretch (weighted spread of t above a tenth of the plate), alpha's sine comes
// instead from the weighted least-squares slope of sdf_k against t_k, sin(alpha): the face's tilt under the plate.
// With a = n / |n| and alpha the angle between a and side u:
//   r0 = sin(alpha) / sigma_sin                         (alignment: pulls alpha to 0)
//   r1 = hinge(|sin(alpha)| - sin(atan mu)) / sigma_cone  (outside the friction cone: a strong extra penalty)
//      + hinge(-cos(alpha)) / sigma_cone                (the normal faces the wrong way: a concave side)
// sin(alpha) = a x (side u) as a 2-D cross product, cos(alpha) = a . (side u).
struct AntipodalResidual {
  static constexpr int kMaxSamples = 32;
  AntipodalResidual(const HeightMap* map, double side, double mu, double sigma_sin, double sigma_cone,
                    double plate_m = 0.015, int samples = 7)
      : map_(map),
        side_(side),
        sin_cone_(std::sin(std::atan(mu))),
        sigma_sin_(sigma_sin),
        sigma_cone_(sigma_cone),
        plate_(plate_m),
        samples_(std::clamp(samples, 1, kMaxSamples)) {}

  // sin and cos of the angle between the contact normal and side u (see above).
  template <typename T>
  void Angles(const T* const x, T* sin_out, T* cos_out) const {
    using std::cos;
    using std::exp;
    using std::sin;
    using std::sqrt;
    const T ux = side_ * cos(x[2]), uy = side_ * sin(x[2]);
    const T vx = -uy, vy = ux;
    const double tau = 0.0005;
    T d[kMaxSamples], nx[kMaxSamples], ny[kMaxSamples];
    T lo = T(1e9);
    for (int k = 0; k < samples_; ++k) {
      const double t = samples_ == 1 ? 0.0 : plate_ * (static_cast<double>(k) / (samples_ - 1) - 0.5);
      const T px = x[0] + x[3] * ux + t * vx, py = x[1] + x[3] * uy + t * vy;
      T gx, gy;
      map_->SdfAndGradient(px, py, &d[k], &gx, &gy);
      const T norm = sqrt(gx * gx + gy * gy + 1e-12);
      nx[k] = gx / norm;
      ny[k] = gy / norm;
      if (d[k] < lo) lo = d[k];
    }
    T sx(0.0), sy(0.0), sw(0.0), st(0.0), sd(0.0);
    T w[kMaxSamples];
    for (int k = 0; k < samples_; ++k) {
      w[k] = exp(-(d[k] - lo) / tau);
      sx += w[k] * nx[k];
      sy += w[k] * ny[k];
      sw += w[k];
      st += w[k] * Plate(k);
      sd += w[k] * d[k];
    }
    const T norm = sqrt(sx * sx + sy * sy + 1e-12);
    const T ax = sx / norm, ay = sy / norm;
    T sin_a = ax * uy - ay * ux;
    const T cos_a = ax * ux + ay * uy;
    // Where the plate touches along a stretch (a flat face), the face's tilt against the plate is better measured
    // by the slope of the signed distances along it than by the normals of a pixelated outline: for a face with
    // outward normal n = cos(alpha) u + sin(alpha) v, sdf(p + t v) = sdf(p) + t sin(alpha), so the weighted
    // least-squares slope is sin(alpha), and the cross product a x u above is -sin(alpha).
    const T tm = st / sw, dm = sd / sw;
    T stt(0.0), std_(0.0);
    for (int k = 0; k < samples_; ++k) {
      stt += w[k] * (Plate(k) - tm) * (Plate(k) - tm);
      std_ += w[k] * (Plate(k) - tm) * (d[k] - dm);
    }
    if (stt / sw > 0.01 * plate_ * plate_) {
      const T slope = std_ / stt;  // sin(alpha)
      sin_a = -slope;
    }
    *sin_out = sin_a;
    *cos_out = cos_a;
  }

  template <typename T>
  bool operator()(const T* const x, T* r) const {
    using std::sqrt;
    T sin_a, cos_a;
    Angles(x, &sin_a, &cos_a);
    const T abs_sin = sqrt(sin_a * sin_a + 1e-12);
    r[0] = sin_a / sigma_sin_;
    r[1] = (SoftHinge(T(abs_sin - sin_cone_), 50.0) + SoftHinge(T(-cos_a), 50.0)) / sigma_cone_;
    return true;
  }

  static ceres::CostFunction* Create(const HeightMap* map, double side, double mu, double sigma_sin, double sigma_cone,
                                     double plate_m = 0.015, int samples = 7) {
    return new ceres::AutoDiffCostFunction<AntipodalResidual, 2, 4>(
        new AntipodalResidual(map, side, mu, sigma_sin, sigma_cone, plate_m, samples));
  }

  double Plate(int k) const { return samples_ == 1 ? 0.0 : plate_ * (static_cast<double>(k) / (samples_ - 1) - 0.5); }

  const HeightMap* map_;
  double side_, sin_cone_, sigma_sin_, sigma_cone_, plate_;
  int samples_;
};

// (c) Clearance. The fingers come down open (inner faces at +-max_opening / 2) and close inwards to the contacts:
// everything they sweep, from just outside the contact to the open finger's outer face and across the plate, must
// be lower than the height z_g where the fingers close, or a finger hits something on the way down or in:
//   r_jk = hinge(H(q_jk) - (z_g - margin)) / sigma_m,   z_g = GraspHeight(H(c))   (fingers stop above the table)
// q_jk = c + side (s + gap + d_j) u + t_k v, with d_j spread from 0 to the sweep's length.
struct ClearanceResidual {
  static constexpr int kAlong = 6, kAcross = 3, kNum = kAlong * kAcross;
  ClearanceResidual(const HeightMap* map, double side, const GripperModel& g, double margin_m, double sigma_m)
      : map_(map), side_(side), g_(g), margin_(margin_m), sigma_(sigma_m) {}

  template <typename T>
  bool operator()(const T* const x, T* r) const {
    using std::cos;
    using std::sin;
    const T ux = side_ * cos(x[2]), uy = side_ * sin(x[2]);
    const T vx = -uy, vy = ux;
    const T top = map_->Height(x[0], x[1]);
    const T zg = T(0.5) * top + SoftHinge(T(0.5 * top - g_.finger_depth_m), 2000.0);  // max(top - depth, top / 2)
    const double gap = 0.0008;                                                        // start just outside the contact
    const T outer = T(0.5 * g_.max_opening_m + g_.finger_width_m);
    for (int j = 0; j < kAlong; ++j) {
      const T d = x[3] + gap + (outer - x[3] - gap) * (static_cast<double>(j) / (kAlong - 1));
      for (int k = 0; k < kAcross; ++k) {
        const double t = g_.plate_size_m * (static_cast<double>(k) / (kAcross - 1) - 0.5);
        const T qx = x[0] + d * ux + t * vx, qy = x[1] + d * uy + t * vy;
        r[j * kAcross + k] = SoftHinge(T(map_->Height(qx, qy) - (zg - margin_)), 5000.0) / sigma_;
      }
    }
    return true;
  }

  static ceres::CostFunction* Create(const HeightMap* map, double side, const GripperModel& g, double margin_m,
                                     double sigma_m) {
    return new ceres::AutoDiffCostFunction<ClearanceResidual, kNum, 4>(
        new ClearanceResidual(map, side, g, margin_m, sigma_m));
  }

  const HeightMap* map_;
  double side_;
  GripperModel g_;
  double margin_, sigma_;
};

// (d) Prior: the grasp stays near its input, weighted by the input's uncertainty,
//   r = ((X - X0) / sigma_c, (Y - Y0) / sigma_c, wrap(phi - phi0) / sigma_phi, (s - s0) / sigma_s),
// with wrap() into [-pi/2, pi/2) since a grasp turned by pi is the same grasp. Hand-written Jacobian:
// diag(1 / sigma_c, 1 / sigma_c, 1 / sigma_phi, 1 / sigma_s) (wrap has slope 1 away from its jumps).
class PriorResidual : public ceres::SizedCostFunction<4, 4> {
 public:
  PriorResidual(const double* x0, double sigma_c, double sigma_phi, double sigma_s)
      : x0_{x0[0], x0[1], x0[2], x0[3]}, sigma_{sigma_c, sigma_c, sigma_phi, sigma_s} {}

  static double WrapHalfPi(double a) {
    a = std::fmod(a + kPi / 2, kPi);
    if (a < 0) a += kPi;
    return a - kPi / 2;
  }

  bool Evaluate(double const* const* p, double* r, double** J) const override {
    const double* x = p[0];
    r[0] = (x[0] - x0_[0]) / sigma_[0];
    r[1] = (x[1] - x0_[1]) / sigma_[1];
    r[2] = WrapHalfPi(x[2] - x0_[2]) / sigma_[2];
    r[3] = (x[3] - x0_[3]) / sigma_[3];
    if (J && J[0]) {
      for (int i = 0; i < 16; ++i) J[0][i] = 0;
      for (int i = 0; i < 4; ++i) J[0][i * 4 + i] = 1 / sigma_[i];
    }
    return true;
  }

 private:
  double x0_[4], sigma_[4];
};

}  // namespace grasp::refine
