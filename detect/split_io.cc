#include <grasp/detect/split_io.h>

#include <utility>

#include <grasp/core/io_util.h>

namespace grasp {

nlohmann::json ToJson(const Split& s) {
  nlohmann::json folds = nlohmann::json::array();
  for (const Fold& f : s.folds)
    folds.push_back({{"fold", f.index}, {"test", f.test}, {"train", f.train}, {"val", f.val}});
  return {{"format", "grasp-split/1"},
          {"kind", ToString(s.kind)},
          {"k", s.k},
          {"seed", s.seed},
          {"val_fraction", s.val_fraction},
          {"folds", folds}};
}

Split SplitFromJson(const nlohmann::json& json, const JsonPlace& where) {
  const JsonIn j(json, where);
  j.Object({"format", "schema", "kind", "k", "seed", "val_fraction", "folds"});
  CheckFormatTag(json, "grasp-split/1", where);
  Split s;
  s.kind = j["kind"].OneOf({"image", "object"}) == "image" ? SplitKind::kImage : SplitKind::kObject;
  s.k = j["k"].Int(NumberRange::AtLeast(2));
  s.seed = j["seed"].Uint64();
  s.val_fraction = j["val_fraction"].Number({0, 1, false, true});
  for (const JsonIn& f : j["folds"].Items()) {
    f.Object({"fold", "test", "train", "val"});
    Fold fold;
    fold.index = f["fold"].Int(NumberRange::NonNegative());
    fold.test = f["test"].Strings();
    fold.train = f["train"].Strings();
    fold.val = f["val"].Strings();
    s.folds.push_back(std::move(fold));
  }
  ValidateSplit(s, where);
  return s;
}

void SaveSplit(const std::filesystem::path& path, const Split& s) { WriteFileAtomic(path, ToJson(s).dump(1) + "\n"); }

Split LoadSplit(const std::filesystem::path& path) {
  const nlohmann::json j = ReadJsonFile(path);
  return SplitFromJson(j, path.string());
}

}  // namespace grasp
