#include <grasp/detect/predictions.h>

#include <cmath>
#include <set>

#include <grasp/core/math.h>
#include <grasp/detect/dataset.h>
#include <grasp/detect/grasp_record_io.h>
#include <grasp/core/io_util.h>
#include <grasp/core/json_io.h>

namespace grasp {

const ImagePredictions* Predictions::Find(const std::string& id) const {
  for (const auto& im : images)
    if (im.id == id) return &im;
  return nullptr;
}

ImagePredictions RankedPredictions(const std::string& id, const std::vector<GraspRect>& ranked, double threshold) {
  ImagePredictions ip;
  ip.id = id;
  for (const GraspRect& r : ranked) {
    PredictedGrasp g;
    g.rect = r;
    g.candidate = r.score >= threshold;
    ip.grasps.push_back(g);
  }
  return ip;
}

Predictions GroundTruthPredictions(const Dataset& ds, double rotate_rad) {
  Predictions p;
  for (const Sample& s : ds.samples) {
    ImagePredictions ip;
    ip.id = s.id;
    for (const auto& g : s.positives) {
      PredictedGrasp pg;
      pg.rect = g.rect;
      pg.rect.theta = WrapAngle(g.rect.theta + rotate_rad);
      ip.grasps.push_back(pg);
    }
    p.images.push_back(std::move(ip));
  }
  return p;
}

Predictions PredictionsFromJson(const nlohmann::json& json, const JsonPlace& where) {
  const JsonIn j(json, where);
  j.Object();
  // Files written before the version key have none; files of another format are refused here.
  CheckFormatTag(json, kPredictionsFormat, where, Untagged::kAccepted);
  Predictions p;
  std::set<std::string> ids;
  // Pixels of the original image: a rectangle may reach past the image's edge, but no image is a million pixels
  // wide. Angles in radians: beyond a turn either way, degrees were meant.
  const NumberRange pixels = NumberRange::Any(1e6), radians = NumberRange::Any(2 * kPi);
  const auto read_rect = [&](const JsonIn& o, GraspRect* r) {  // x, y, theta (wrapped), w, h
    r->x = o["x"].Number(pixels);
    r->y = o["y"].Number(pixels);
    r->theta = WrapAngle(o["theta"].Number(radians));
    r->w = o["w"].Number(NumberRange::Positive(1e6));
    r->h = o["h"].Number(NumberRange::Positive(1e6));
  };
  for (const JsonIn& im : j["images"].Items()) {
    im.Object();
    ImagePredictions ip;
    ip.id = im["id"].NonEmptyString();
    if (!ids.insert(ip.id).second) im["id"].Fail("image id " + ip.id + " listed twice");
    if (const auto gs = im.Find("grasps")) {
      for (const JsonIn& g : gs->Items()) {
        g.Object();
        PredictedGrasp pg;
        pg.extra = g.json();
        read_rect(g, &pg.rect);
        pg.rect.score = 1.0;
        g.Get("score", &pg.rect.score);  // a ranking key of any sign (not every detector's is a probability)
        if (const auto c = g.Find("candidate")) pg.candidate = c->Bool();
        if (const auto in = g.Find("input")) {
          in->Object({"x", "y", "theta", "w", "h"});
          GraspRect r;
          read_rect(*in, &r);
          r.score = pg.rect.score;
          pg.input = r;
        }
        if (const auto r = g.Find("grasp3d")) pg.grasp3d = Grasp3DFromJson(*r);
        if (const auto r = g.Find("refine_report")) pg.refine_report = RefineReportFromJson(*r);
        for (const char* key : {"x", "y", "theta", "w", "h", "score", "candidate", "input", "grasp3d", "refine_report"})
          pg.extra.erase(key);
        ip.grasps.push_back(std::move(pg));
      }
    }
    ip.extra = im.json();
    ip.extra.erase("id");
    ip.extra.erase("grasps");
    p.images.push_back(std::move(ip));
  }
  if (j.Has("gripper")) p.gripper = GripperFromJson(json.at("gripper"), where.Key("gripper"));
  if (j.Has("camera")) p.camera = CameraFileFromJson(json.at("camera"), where.Key("camera"));
  return p;
}

nlohmann::json ToJson(const Predictions& p) {
  nlohmann::json images = nlohmann::json::array();
  for (const auto& im : p.images) {
    nlohmann::json gs = nlohmann::json::array();
    for (const auto& g : im.grasps) {
      nlohmann::json o = {{"x", g.rect.x}, {"y", g.rect.y}, {"theta", g.rect.theta},
                          {"w", g.rect.w}, {"h", g.rect.h}, {"score", g.rect.score}};
      if (g.candidate) o["candidate"] = *g.candidate;
      if (const auto& in = g.input)
        o["input"] = {{"x", in->x}, {"y", in->y}, {"theta", in->theta}, {"w", in->w}, {"h", in->h}};
      if (g.grasp3d) o["grasp3d"] = ToJson(*g.grasp3d);
      if (g.refine_report) o["refine_report"] = ToJson(*g.refine_report);
      for (auto it = g.extra.begin(); it != g.extra.end(); ++it) o[it.key()] = it.value();
      gs.push_back(std::move(o));
    }
    nlohmann::json o = {{"id", im.id}, {"grasps", gs}};
    for (auto it = im.extra.begin(); it != im.extra.end(); ++it) o[it.key()] = it.value();
    images.push_back(std::move(o));
  }
  nlohmann::json out = {{"format", kPredictionsFormat}, {"images", images}};
  if (p.gripper) out["gripper"] = ToJson(*p.gripper);
  if (p.camera) out["camera"] = ToJson(*p.camera);
  return out;
}

Predictions LoadPredictions(const std::filesystem::path& path) {
  const nlohmann::json j = ReadJsonFile(path);
  return PredictionsFromJson(j, path.string());
}

void SavePredictions(const std::filesystem::path& path, const Predictions& p) {
  WriteFileAtomic(path, ToJson(p).dump(1) + "\n");
}

}  // namespace grasp
