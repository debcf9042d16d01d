#include <grasp/detect/net/config.h>

#include <cstdio>
#include <stdexcept>

#include <grasp/core/io_util.h>

namespace grasp::net {

AngleHead AngleHeadFromString(const std::string& s) {
  if (s == "reg") return AngleHead::kReg;
  if (s == "cls") return AngleHead::kCls;
  if (s == "rot") return AngleHead::kRot;
  throw std::invalid_argument("angle_head \"" + s + "\" is not one of reg, cls, rot");
}

std::string ToString(AngleHead h) { return h == AngleHead::kReg ? "reg" : h == AngleHead::kCls ? "cls" : "rot"; }

int AngleOutputs(AngleHead h) { return h == AngleHead::kReg ? 1 : h == AngleHead::kCls ? 18 : 6; }

void GraspNetConfig::Check() const {
  if (!(width > 0 && width <= 4)) throw std::invalid_argument("width must be in (0, 4]");
  if (anchors != 1 && anchors != 7) throw std::invalid_argument("anchors must be 1 or 7");
  if (rem_channels < 8) throw std::invalid_argument("rem_channels must be at least 8");
}

ModelScale ScaleOf(const ModelMeta& m) {
  return m.train_px_per_m > 0 ? ModelScale{m.train_px_per_m, true} : ModelScale{kCornellPixelsPerM, false};
}

std::string ModelScale::Describe() const {
  char b[160];
  std::snprintf(b, sizeof b,
                recorded ? "%.0f px/m, recorded in the model file"
                         : "%.0f px/m, assumed (Cornell's: the model file records no scale)",
                px_per_m);
  return b;
}

}  // namespace grasp::net
