#include <grasp/detect/predictions.h>

#include <cmath>
#include <set>

#include <grasp/detect/dataset.h>
#include <grasp/core/io_util.h>
#include <grasp/core/json_io.h>

namespace grasp {

const ImagePredictions* Predictions::Find(const std::string& id) const {
  for (const auto& im : images)
    if (im.id == id) return &im;
  return nullptr;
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

Predictions PredictionsFromJson(const nlohmann::json& j, const std::string& where) {
  Predictions p;
  if (!j.is_object() || !j.contains("images") || !j["images"].is_array())
    throw InputError(where + ": expected an object with an \"images\" list");
  // Files written before the version key have none; files of another format are refused here.
  CheckFormatTag(j, kPredictionsFormat, where, true);
  std::set<std::string> ids;
  const auto& images = j["images"];
  for (size_t i = 0; i < images.size(); ++i) {
    const std::string path = "images[" + std::to_string(i) + "]";
    const auto& im = images[i];
    if (!im.is_object() || !im.contains("id") || !im["id"].is_string())
      throw InputError(where + ": " + path + ": expected an object with a string \"id\"");
    ImagePredictions ip;
    ip.id = im["id"].get<std::string>();
    if (!ids.insert(ip.id).second) throw InputError(where + ": " + path + ": image id " + ip.id + " listed twice");
    if (im.contains("grasps")) {
      if (!im["grasps"].is_array()) throw InputError(where + ": " + path + ".grasps: expected a list");
      const auto& gs = im["grasps"];
      for (size_t g = 0; g < gs.size(); ++g) {
        const std::string gpath = path + ".grasps[" + std::to_string(g) + "]";
        if (!gs[g].is_object()) throw InputError(where + ": " + gpath + ": expected an object");
        PredictedGrasp pg;
        pg.extra = gs[g];
        auto num = [&](const char* key, bool required, double fallback) -> double {
          if (!gs[g].contains(key)) {
            if (required) throw InputError(where + ": " + gpath + ": missing \"" + key + "\"");
            return fallback;
          }
          const auto& v = gs[g][key];
          if (!v.is_number() || !std::isfinite(v.get<double>()))
            throw InputError(where + ": " + gpath + "." + key + ": expected a finite number");
          pg.extra.erase(key);
          return v.get<double>();
        };
        pg.rect.x = num("x", true, 0);
        pg.rect.y = num("y", true, 0);
        pg.rect.theta = WrapAngle(num("theta", true, 0));
        pg.rect.w = num("w", true, 0);
        pg.rect.h = num("h", true, 0);
        pg.rect.score = num("score", false, 1.0);
        if (pg.rect.w <= 0 || pg.rect.h <= 0)
          throw InputError(where + ": " + gpath + ": w and h must be positive");
        ip.grasps.push_back(std::move(pg));
      }
    }
    ip.extra = im;
    ip.extra.erase("id");
    ip.extra.erase("grasps");
    p.images.push_back(std::move(ip));
  }
  return p;
}

nlohmann::json ToJson(const Predictions& p) {
  nlohmann::json images = nlohmann::json::array();
  for (const auto& im : p.images) {
    nlohmann::json gs = nlohmann::json::array();
    for (const auto& g : im.grasps) {
      nlohmann::json o = {{"x", g.rect.x}, {"y", g.rect.y}, {"theta", g.rect.theta},
                          {"w", g.rect.w}, {"h", g.rect.h}, {"score", g.rect.score}};
      for (auto it = g.extra.begin(); it != g.extra.end(); ++it) o[it.key()] = it.value();
      gs.push_back(std::move(o));
    }
    nlohmann::json o = {{"id", im.id}, {"grasps", gs}};
    for (auto it = im.extra.begin(); it != im.extra.end(); ++it) o[it.key()] = it.value();
    images.push_back(std::move(o));
  }
  return {{"format", kPredictionsFormat}, {"images", images}};
}

Predictions LoadPredictions(const std::filesystem::path& path) {
  const nlohmann::json j = ReadJsonFile(path);
  return PredictionsFromJson(j, path.string());
}

void SavePredictions(const std::filesystem::path& path, const Predictions& p) {
  WriteFileAtomic(path, ToJson(p).dump(1) + "\n");
}

}  // namespace grasp
