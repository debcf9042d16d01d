#include <grasp/detect/predictions_io.h>

#include <initializer_list>
#include <set>
#include <string>

#include <grasp/core/camera_file_io.h>
#include <grasp/core/gripper_io.h>
#include <grasp/core/io_util.h>
#include <grasp/core/math.h>
#include <grasp/detect/grasp_record_io.h>

namespace grasp {

namespace {

// The members of the object `o` other than `known`, as the JSON text of an object (empty when there are none).
std::string ExtraJson(nlohmann::json o, std::initializer_list<const char*> known) {
  for (const char* key : known) o.erase(key);
  return o.empty() ? std::string() : o.dump();
}

// Sets the members of `extra_json` (ExtraJson's text; empty: none) on the object `o`.
void AddExtra(const std::string& extra_json, nlohmann::json* o) {
  if (extra_json.empty()) return;
  const nlohmann::json extra = nlohmann::json::parse(extra_json);
  for (auto it = extra.begin(); it != extra.end(); ++it) (*o)[it.key()] = it.value();
}

}  // namespace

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
        read_rect(g, &pg.rect);
        pg.rect.score = 1.0;
        g.Get("score", &pg.rect.score);  // a ranking key of any sign (not every detector's is a probability)
        if (const auto c = g.Find("candidate")) pg.candidate = c->Bool();
        if (const auto d = g.Find("depth_rank")) {
          d->Object({"object", "spans", "extent_px", "offset_px", "narrowest_px", "score"});
          DepthRankRecord r;
          r.object = (*d)["object"].Int(NumberRange::Closed(0, 1e9));
          r.spans = (*d)["spans"].Bool();
          r.extent_px = (*d)["extent_px"].Number(NumberRange::NonNegative(1e6));
          r.offset_px = (*d)["offset_px"].Number(NumberRange::NonNegative(1e6));
          r.narrowest_px = (*d)["narrowest_px"].Number(NumberRange::NonNegative(1e6));
          r.score = (*d)["score"].Number(NumberRange::Any(1e6));
          pg.depth_rank = r;
        }
        if (const auto in = g.Find("input")) {
          in->Object({"x", "y", "theta", "w", "h"});
          GraspRect r;
          read_rect(*in, &r);
          r.score = pg.rect.score;
          pg.input = r;
        }
        if (const auto r = g.Find("grasp3d")) pg.grasp3d = Grasp3DFromJson(*r);
        if (const auto r = g.Find("refine_report")) pg.refine_report = RefineReportFromJson(*r);
        pg.extra_json = ExtraJson(g.json(), {"x", "y", "theta", "w", "h", "score", "candidate", "depth_rank", "input",
                                             "grasp3d", "refine_report"});
        ip.grasps.push_back(std::move(pg));
      }
    }
    ip.extra_json = ExtraJson(im.json(), {"id", "grasps"});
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
      if (const auto& d = g.depth_rank)
        o["depth_rank"] = {{"object", d->object},
                           {"spans", d->spans},
                           {"extent_px", d->extent_px},
                           {"offset_px", d->offset_px},
                           {"narrowest_px", d->narrowest_px},
                           {"score", d->score}};
      if (const auto& in = g.input)
        o["input"] = {{"x", in->x}, {"y", in->y}, {"theta", in->theta}, {"w", in->w}, {"h", in->h}};
      if (g.grasp3d) o["grasp3d"] = ToJson(*g.grasp3d);
      if (g.refine_report) o["refine_report"] = ToJson(*g.refine_report);
      AddExtra(g.extra_json, &o);
      gs.push_back(std::move(o));
    }
    nlohmann::json o = {{"id", im.id}, {"grasps", gs}};
    AddExtra(im.extra_json, &o);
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
