// TrainConfig's JSON (trainer_io.h), without libtorch.
#include <grasp/detect/net/trainer_io.h>

#include <string>

#include <grasp/core/io_util.h>

namespace grasp::net {

nlohmann::json ToJson(const TrainConfig& c) {
  const AugmentOptions& a = c.augment;
  const LossWeights& l = c.loss;
  const TrainOptions& t = c.train;
  nlohmann::json j = {{"format", kTrainFormat},
                      {"net", ToJson(c.net)},
                      {"augment",
                       {{"crop_px", a.crop_px},
                        {"input_px", a.input_px},
                        {"max_shift_px", a.max_shift_px},
                        {"rotate_deg", a.rotate_deg},
                        {"scale_min", a.scale_min},
                        {"scale_max", a.scale_max},
                        {"flip", a.flip},
                        {"depth_noise", a.depth_noise}}},
                      {"encoding", {{"depth_span_m", c.encoding.depth_span_m}}},
                      {"loss",
                       {{"coord", l.coord},
                        {"angle", l.angle},
                        {"confidence", l.confidence},
                        {"no_object", l.no_object},
                        {"ignore_iou", l.ignore_iou},
                        {"intermediate", l.intermediate}}},
                      {"train",
                       {{"epochs", t.epochs},
                        {"batch", t.batch},
                        {"views_per_sample", t.views_per_sample},
                        {"lr", t.lr},
                        {"weight_decay", t.weight_decay},
                        {"warmup_epochs", t.warmup_epochs},
                        {"seed", t.seed},
                        {"threads", t.threads}}},
                      {"data", {{"synth_count", c.synth_count}, {"synth_seed", c.synth_seed}}}};
  // Written only when on, so that run folders started before the key existed still resume (their config.json
  // must equal this).
  if (t.ema > 0) j["train"]["ema"] = t.ema;
  if (!t.init.empty()) j["train"]["init"] = t.init;
  if (a.depth_dropout > 0) j["augment"]["depth_dropout"] = a.depth_dropout;
  if (c.train_px_per_m != kCornellPixelsPerM) j["data"]["px_per_m"] = c.train_px_per_m;
  if (!c.datasets.empty()) {
    nlohmann::json d = nlohmann::json::array();
    for (const ExtraDataset& e : c.datasets) d.push_back({{"path", e.path}, {"kind", ToString(e.kind)}});
    j["data"]["datasets"] = d;
  }
  return j;
}

TrainConfig TrainConfigFromJson(const nlohmann::json& json, const JsonPlace& where) {
  const JsonIn j(json, where);
  j.Object({"format", "schema", "net", "augment", "encoding", "loss", "train", "data"});
  CheckFormatTag(json, kTrainFormat, where, Untagged::kAccepted);
  TrainConfig c;
  // Every key is optional (its default stays); 0 is allowed where it turns a term off.
  if (const auto n = j.Find("net")) c.net = GraspNetConfigFromJson(*n);
  if (const auto a = j.Find("augment")) {
    a->Object({"crop_px", "input_px", "max_shift_px", "rotate_deg", "scale_min", "scale_max", "flip", "depth_noise",
               "depth_dropout"});
    AugmentOptions& o = c.augment;
    ReadAugmentSizes(*a, &o);
    a->Get("max_shift_px", &o.max_shift_px, NumberRange::NonNegative(8192));
    a->Get("rotate_deg", &o.rotate_deg, NumberRange::Closed(0, 180));
    a->Get("scale_min", &o.scale_min, NumberRange::Positive(100));
    a->Get("scale_max", &o.scale_max, NumberRange::Positive(100));
    if (o.scale_max < o.scale_min)
      a->at().Key(a->Has("scale_max") ? "scale_max" : "scale_min").Fail("scale_max must be at least scale_min");
    a->Get("flip", &o.flip);
    a->Get("depth_noise", &o.depth_noise, NumberRange::NonNegative(1));  // of the encoded channel, in [0, 1]
    a->Get("depth_dropout", &o.depth_dropout, NumberRange::Closed(0, 1));
  }
  if (const auto e = j.Find("encoding")) {
    e->Object({"depth_span_m"});
    e->Get("depth_span_m", &c.encoding.depth_span_m, NumberRange::Positive(10));
  }
  if (const auto l = j.Find("loss")) {
    l->Object({"coord", "angle", "confidence", "no_object", "ignore_iou", "intermediate"});
    LossWeights& o = c.loss;
    const NumberRange weight = NumberRange::NonNegative(1e6);
    l->Get("coord", &o.coord, weight), l->Get("angle", &o.angle, weight), l->Get("confidence", &o.confidence, weight);
    l->Get("no_object", &o.no_object, weight), l->Get("intermediate", &o.intermediate, weight);
    l->Get("ignore_iou", &o.ignore_iou, NumberRange::Closed(0, 1));
  }
  if (const auto t = j.Find("train")) {
    t->Object({"epochs", "batch", "views_per_sample", "lr", "weight_decay", "warmup_epochs", "seed", "threads", "ema",
               "init"});
    TrainOptions& o = c.train;
    t->Get("epochs", &o.epochs, NumberRange::Closed(1, 1e6));
    t->Get("batch", &o.batch, NumberRange::Closed(1, 1e5));
    t->Get("views_per_sample", &o.views_per_sample, NumberRange::Closed(1, 1e5));
    t->Get("lr", &o.lr, NumberRange::Positive(10));
    t->Get("weight_decay", &o.weight_decay, NumberRange::NonNegative(10));
    t->Get("warmup_epochs", &o.warmup_epochs, NumberRange::Closed(0, 1e6));
    t->Get("seed", &o.seed);
    t->Get("threads", &o.threads, NumberRange::Closed(1, 4096));
    t->Get("ema", &o.ema, {0, 1, false, true});
    t->Get("init", &o.init);
  }
  if (const auto d = j.Find("data")) {
    d->Object({"synth_count", "synth_seed", "datasets", "px_per_m"});
    d->Get("synth_count", &c.synth_count, NumberRange::Closed(0, 1e7));
    d->Get("px_per_m", &c.train_px_per_m, NumberRange::Positive(1e6));
    d->Get("synth_seed", &c.synth_seed);
    if (const auto list = d->Find("datasets"))
      for (const JsonIn& e : list->Items()) {
        e.Object({"path", "kind"});
        ExtraDataset x;
        x.path = e["path"].NonEmptyString();
        if (const auto k = e.Find("kind")) {
          try {
            x.kind = DatasetKindFromString(k->String());
          } catch (const InputError& err) {
            k->Fail(err.what());
          }
        }
        c.datasets.push_back(x);
      }
  }
  try {
    c.Check();
  } catch (const InputError& e) {
    where.Fail(e.what());
  }
  return c;
}

TrainConfig LoadTrainConfig(const std::filesystem::path& path) {
  TrainConfig c = TrainConfigFromJson(ReadJsonFile(path), path.string());
  c.base_dir = path.parent_path();
  return c;
}

void SaveHoldOutIds(const std::filesystem::path& path, const std::vector<std::string>& ids) {
  WriteFileAtomic(path, nlohmann::json(ids).dump() + "\n");
}

}  // namespace grasp::net
