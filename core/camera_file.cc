#include <grasp/core/camera_file.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <grasp/core/io_util.h>
#include <grasp/core/math.h>

namespace grasp {

std::string ToString(IntrinsicsSource s) { return s == IntrinsicsSource::kNominal ? "nominal" : "calibrated"; }

bool CameraFile::HasDistortion() const {
  return distortion && std::any_of(distortion->begin(), distortion->end(), [](double k) { return k != 0; });
}

}  // namespace grasp
