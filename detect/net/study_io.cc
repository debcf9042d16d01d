#include <grasp/detect/net/study_io.h>

#include <nlohmann/json.hpp>

#include <grasp/core/io_util.h>
#include <grasp/core/json_io.h>
#include <grasp/detect/eval_io.h>
#include <grasp/detect/net/config_io.h>
#include <grasp/detect/net/trainer_io.h>
#include <grasp/detect/split_io.h>

namespace grasp::net {

std::string StudyTitle(const TrainConfig& cfg, SplitKind kind) {
  const nlohmann::json net_cfg = ToJson(cfg.net);
  return net_cfg["angle_head"].get<std::string>() + (cfg.net.rem ? " + REM" : "") + ", " +
         std::to_string(cfg.net.anchors) + " anchor(s), width " + net_cfg["width"].dump() + ", " + ToString(kind) +
         "-wise";
}

void SaveStudyReport(const std::filesystem::path& path, const StudyReport& rep, const TrainConfig& cfg) {
  nlohmann::json j = ToJson(rep.eval);
  j["title"] = rep.title;
  j["config"] = ToJson(cfg);
  j["best_epochs"] = rep.best_epochs;
  WriteFileAtomic(path, j.dump(1) + "\n");
}

EvalReport LoadStudyReport(const std::filesystem::path& path, std::string* title) {
  const std::string where = path.string();
  const nlohmann::json j = ReadJsonFile(path);
  const EvalReport r = EvalReportFromJson(j, where);
  JsonIn(j, where).Get("title", title);
  return r;
}

bool SameSplitJson(const Split& a, const Split& b) { return ToJson(a) == ToJson(b); }

}  // namespace grasp::net
