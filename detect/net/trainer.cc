#include <grasp/detect/net/trainer.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include <grasp/core/image_io.h>
#include <grasp/core/io_util.h>
#include <grasp/core/json_io.h>
#include <grasp/core/math.h>
#include <grasp/core/plot.h>
#include <grasp/detect/net/checkpoint.h>
#include <grasp/detect/net/darknet.h>
#include <grasp/detect/net/grasp_loss.h>
#include <grasp/detect/net/grasp_net.h>
#include <grasp/detect/net/model_file.h>

namespace grasp::net {

void TrainConfig::Check() const {
  try {
    net.Check();
  } catch (const std::invalid_argument& e) {
    throw InputError(std::string("net: ") + e.what());
  }
  augment.Check();
  if (!(encoding.depth_span_m > 0)) throw InputError("encoding.depth_span_m must be positive");
  if (train.epochs < 1) throw InputError("train.epochs must be at least 1");
  if (train.batch < 1) throw InputError("train.batch must be at least 1");
  if (train.views_per_sample < 1) throw InputError("train.views_per_sample must be at least 1");
  if (!(train.lr > 0)) throw InputError("train.lr must be positive");
  if (!(train.weight_decay >= 0)) throw InputError("train.weight_decay must be >= 0");
  if (train.warmup_epochs < 0) throw InputError("train.warmup_epochs must be >= 0");
  if (train.threads < 1) throw InputError("train.threads must be at least 1");
  if (!(train.ema >= 0 && train.ema < 1)) throw InputError("train.ema must be in [0, 1)");
  if (synth_count < 0) throw InputError("data.synth_count must be >= 0");
  for (size_t i = 0; i < datasets.size(); ++i) {
    if (datasets[i].path.empty()) throw InputError("data.datasets[" + std::to_string(i) + "].path is empty");
  }
  if (augment.input_px % 32 != 0) throw InputError("augment.input_px must be a multiple of 32 (the network's stride)");
}

nlohmann::json ToJson(const TrainConfig& c) {
  const AugmentOptions& a = c.augment;
  const LossWeights& l = c.loss;
  const TrainOptions& t = c.train;
  nlohmann::json j = {{"format", kTrainFormat},
          {"net", ToJson(c.net)},
          {"augment",
           {{"crop_px", a.crop_px}, {"input_px", a.input_px}, {"max_shift_px", a.max_shift_px},
            {"rotate_deg", a.rotate_deg}, {"scale_min", a.scale_min}, {"scale_max", a.scale_max},
            {"flip", a.flip}, {"depth_noise", a.depth_noise}}},
          {"encoding", {{"depth_span_m", c.encoding.depth_span_m}}},
          {"loss",
           {{"coord", l.coord}, {"angle", l.angle}, {"confidence", l.confidence}, {"no_object", l.no_object},
            {"ignore_iou", l.ignore_iou}, {"intermediate", l.intermediate}}},
          {"train",
           {{"epochs", t.epochs}, {"batch", t.batch}, {"views_per_sample", t.views_per_sample}, {"lr", t.lr},
            {"weight_decay", t.weight_decay}, {"warmup_epochs", t.warmup_epochs}, {"seed", t.seed},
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

std::filesystem::path TrainConfig::Resolve(const std::string& p) const {
  const std::filesystem::path q(p);
  return q.is_absolute() || base_dir.empty() ? q : base_dir / q;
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

TrainSample EncodeSample(const Sample& s, const RgbdEncodingOptions& enc) {
  TrainSample t;
  t.id = s.id;
  if (s.rgb_only) {
    // No depth: every pixel "no measurement" (D = 0.5), the black fill outside the turned frame "no image"
    // (R = G = 0 there already, D = 0.5); then back to the original frame's pixel scale.
    const cv::Mat bgr = ReadColor(s.rgb_path);
    std::vector<cv::Mat> bgr_ch, ch(3);
    cv::split(bgr, bgr_ch);
    bgr_ch[2].convertTo(ch[0], CV_32F, 1.0 / 255);
    bgr_ch[1].convertTo(ch[1], CV_32F, 1.0 / 255);
    ch[2] = cv::Mat(bgr.size(), CV_32F, cv::Scalar(kNoImageDepth));  // as EncodeRgbd encodes a hole
    cv::Mat enc_f;
    cv::merge(ch, enc_f);
    enc_f.setTo(cv::Scalar(0, 0, kNoImageDepth), NoImageMask(bgr));
    const double k = 1.0 / s.pixel_scale;
    cv::Mat big;
    cv::resize(enc_f, big, cv::Size(), k, k, cv::INTER_LINEAR);
    big.convertTo(t.encoded, CV_8UC3, 255.0);
    t.source.fill_no_image = true;
    t.source.max_shift_px = kPreCutViewShiftPx;
    for (const LabelledGrasp& g : s.positives) {
      GraspRect r = g.rect;
      r.x *= k, r.y *= k, r.w *= k, r.h *= k;
      t.positives.push_back(r);
      t.labelled.push_back(MakeLabelled(r));
    }
    return t;
  }
  const cv::Mat bgr = ReadColor(s.rgb_path);
  const cv::Mat depth = LoadSampleDepth(s);
  if (bgr.size() != depth.size()) throw InputError(s.depth_path.string() + ": depth size differs from the colour's");
  EncodeRgbd(bgr, depth, enc).convertTo(t.encoded, CV_8UC3, 255.0);
  t.labelled = s.positives;
  for (const LabelledGrasp& g : s.positives) t.positives.push_back(g.rect);
  return t;
}

std::vector<TrainSample> EncodeSamples(const Dataset& ds, const std::vector<std::string>& ids,
                                       const RgbdEncodingOptions& enc) {
  std::vector<TrainSample> out;
  for (const std::string& id : ids) {
    const Sample* s = ds.Find(id);
    if (!s) throw InputError(ds.root.string() + ": no sample " + id);
    out.push_back(EncodeSample(*s, enc));
  }
  return out;
}

std::vector<TrainSample> EncodeAll(const Dataset& ds, const RgbdEncodingOptions& enc) {
  std::vector<TrainSample> out;
  for (const Sample& s : ds.samples) out.push_back(EncodeSample(s, enc));
  return out;
}

std::array<double, 3> TopOneAccuracy(Detector& det, const std::vector<TrainSample>& samples) {
  static const double kThresholds[3] = {0.25, 0.30, 0.35};
  std::array<double, 3> acc{0, 0, 0};
  if (samples.empty()) return {-1, -1, -1};
  for (const TrainSample& s : samples) {
    const Detection d = det.DetectEncoded(s.encoded);
    for (int t = 0; t < 3; ++t) {
      MetricOptions mo;
      mo.iou_threshold = kThresholds[t];
      acc[t] += IsCorrectGrasp(d.ranked.front(), s.labelled, mo);
    }
  }
  for (double& a : acc) a /= samples.size();
  return acc;
}

void WriteTrainLog(const std::filesystem::path& run_dir, const std::vector<EpochLog>& log) {
  std::ostringstream csv;
  csv << "epoch,loss,coord,confidence,no_object,angle,intermediate,lr,seconds,val_acc_025,val_acc_030,val_acc_035\n";
  PlotSeries s{"val IoU 0.25", {}, {}};
  for (const EpochLog& e : log) {
    csv << e.epoch << ',' << e.loss << ',' << e.coord << ',' << e.confidence << ',' << e.no_object << ','
        << e.angle << ',' << e.intermediate << ',' << e.lr << ',' << e.seconds;
    for (double a : e.val_accuracy) csv << ',' << (a < 0 ? std::string() : std::to_string(a));
    csv << '\n';
    if (e.val_accuracy[0] >= 0) s.x.push_back(e.epoch), s.y.push_back(100 * e.val_accuracy[0]);
  }
  WriteFileAtomic(run_dir / "log.csv", csv.str());
  if (!s.x.empty()) {
    PlotOptions po;
    po.title = "validation top-1 accuracy";
    WriteImageAtomic(run_dir / "val_accuracy.png", DrawLinePlot({s}, po));
  }
}

std::vector<EpochLog> ReadTrainLog(const std::filesystem::path& log_csv) {
  const std::string where = log_csv.string();
  std::istringstream csv(ReadTextFile(log_csv));
  const auto cells = [](const std::string& line) {
    std::vector<std::string> c;
    std::stringstream ls(line);
    for (std::string v; std::getline(ls, v, ',');) c.push_back(v);
    if (!line.empty() && line.back() == ',') c.push_back("");  // getline drops a last empty cell
    return c;
  };
  std::string line;
  if (!std::getline(csv, line)) throw InputError(where + ": empty (no header line)");
  const std::vector<std::string> header = cells(line);
  const auto column = [&](const std::string& name) -> size_t {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) throw InputError(where + ": no column \"" + name + "\"");
    return static_cast<size_t>(it - header.begin());
  };
  const size_t c_epoch = column("epoch"), c_loss = column("loss"), c_coord = column("coord");
  const size_t c_conf = column("confidence"), c_noobj = column("no_object"), c_angle = column("angle");
  const size_t c_mid = column("intermediate"), c_lr = column("lr"), c_sec = column("seconds");
  const size_t c_val[3] = {column("val_acc_025"), column("val_acc_030"), column("val_acc_035")};
  std::vector<EpochLog> log;
  for (int n = 2; std::getline(csv, line); ++n) {
    if (line.empty()) continue;
    const std::vector<std::string> c = cells(line);
    const auto num = [&](size_t i, double empty_value) {
      if (i >= c.size() || c[i].empty()) return empty_value;
      try {
        return std::stod(c[i]);
      } catch (const std::exception&) {
        throw InputError(where + ": line " + std::to_string(n) + ": \"" + header[i] + "\" is not a number");
      }
    };
    EpochLog e;
    e.epoch = static_cast<int>(num(c_epoch, 0));
    e.loss = num(c_loss, 0), e.coord = num(c_coord, 0), e.confidence = num(c_conf, 0);
    e.no_object = num(c_noobj, 0), e.angle = num(c_angle, 0), e.intermediate = num(c_mid, 0);
    e.lr = num(c_lr, 0), e.seconds = num(c_sec, 0);
    for (int t = 0; t < 3; ++t) e.val_accuracy[t] = num(c_val[t], -1);
    log.push_back(e);
  }
  return log;
}

namespace {

// A config without its version key: run folders written before "format" hold "schema" and must still resume.
nlohmann::json WithoutFormatTag(nlohmann::json j) {
  if (j.is_object()) j.erase("format"), j.erase("schema");
  return j;
}

nlohmann::json LogToJson(const std::vector<EpochLog>& log) {
  nlohmann::json a = nlohmann::json::array();
  for (const EpochLog& e : log)
    a.push_back({e.epoch, e.loss, e.coord, e.confidence, e.no_object, e.angle, e.intermediate, e.lr, e.seconds,
                 e.val_accuracy[0], e.val_accuracy[1], e.val_accuracy[2]});
  return a;
}

std::vector<EpochLog> LogFromJson(const nlohmann::json& a) {
  std::vector<EpochLog> log;
  for (const auto& r : a) {
    EpochLog e;
    e.epoch = r[0], e.loss = r[1], e.coord = r[2], e.confidence = r[3], e.no_object = r[4], e.angle = r[5];
    e.intermediate = r[6], e.lr = r[7], e.seconds = r[8];
    e.val_accuracy = {r[9].get<double>(), r[10].get<double>(), r[11].get<double>()};
    log.push_back(e);
  }
  return log;
}

double LearningRate(const TrainOptions& t, double epoch_progress) {
  if (t.warmup_epochs > 0 && epoch_progress < t.warmup_epochs)
    return t.lr * (0.1 + 0.9 * epoch_progress / t.warmup_epochs);
  const double span = std::max(1, t.epochs - t.warmup_epochs);
  const double p = std::clamp((epoch_progress - t.warmup_epochs) / span, 0.0, 1.0);
  return t.lr * 0.5 * (1 + std::cos(kPi * p));
}

// ema += (1 - decay) (model - ema) for every parameter and floating-point buffer; integer buffers are copied.
void UpdateAverage(GraspNet& ema, GraspNet& model, double decay) {
  torch::NoGradGuard no_grad;
  const auto ep = ema->named_parameters(true), mp = model->named_parameters(true);
  for (const auto& kv : mp) ep[kv.key()].mul_(decay).add_(kv.value().detach(), 1 - decay);
  const auto eb = ema->named_buffers(true), mb = model->named_buffers(true);
  for (const auto& kv : mb) {
    torch::Tensor e = eb[kv.key()];
    if (e.is_floating_point())
      e.mul_(decay).add_(kv.value(), 1 - decay);
    else
      e.copy_(kv.value());
  }
}

}  // namespace

TrainResult Train(const TrainConfig& cfg, const std::vector<TrainSample>& train, const std::vector<TrainSample>& val,
                  const std::filesystem::path& run_dir, bool resume,
                  const std::function<void(const TrainProgress&)>& progress) {
  cfg.Check();
  if (train.empty()) throw InputError("training set is empty");
  CreateOutputFolder(run_dir);
  const std::filesystem::path ckpt = run_dir / "last.pt", cfg_path = run_dir / "config.json";
  const nlohmann::json cfg_json = ToJson(cfg);
  torch::set_num_threads(cfg.train.threads);
  torch::manual_seed(cfg.train.seed);
  GraspNet model(cfg.net);
  torch::optim::Adam opt(model->parameters(),
                         torch::optim::AdamOptions(cfg.train.lr).weight_decay(cfg.train.weight_decay));
  // The weight average (train.ema): starts as the initial weights, never trained directly, always in eval mode.
  std::optional<GraspNet> ema;
  if (cfg.train.ema > 0) {
    ema.emplace(cfg.net);
    UpdateAverage(*ema, model, 0.0);
    (*ema)->eval();
  }
  std::mt19937_64 rng(cfg.train.seed);
  TrainResult res;
  int start_epoch = 0;
  if (!cfg.train.init.empty() && !std::filesystem::exists(ckpt)) {
    // Fine-tuning: the pre-trained weights (and BatchNorm statistics) of a network of the same shape.
    const std::filesystem::path init = cfg.Resolve(cfg.train.init);
    ModelMeta was;
    GraspNet pre = LoadModel(init, &was);
    if (ToJson(was.net) != ToJson(cfg.net))
      throw InputError(init.string() + ": train.init is a network of another shape (" + ToJson(was.net).dump() +
                       ") than the config's \"net\" (" + ToJson(cfg.net).dump() + ")");
    UpdateAverage(model, pre, 0.0);
    if (ema) UpdateAverage(*ema, model, 0.0);
  }
  if (std::filesystem::exists(ckpt)) {
    if (!resume) throw InputError(ckpt.string() + ": the run folder already holds a checkpoint (resume it, or start another run folder)");
    const nlohmann::json was = ReadJsonFile(cfg_path);
    if (WithoutFormatTag(was) != WithoutFormatTag(cfg_json))
      throw InputError(cfg_path.string() + ": the run was started with a different config; resume needs the same");
    const std::string state_text = LoadCheckpoint(ckpt, cfg, model, ema ? &*ema : nullptr, opt);
    const std::string where = ckpt.string() + ": state";
    const nlohmann::json state = ParseJsonText(state_text, where);
    try {  // written by this function: a wrong type is a damaged file
      start_epoch = state.at("epoch");
      std::istringstream r(state.at("rng").get<std::string>());
      r >> rng;
      res.log = LogFromJson(state.at("log"));
      res.best_epoch = state.at("best_epoch");
      res.best_val_accuracy = state.at("best_val");
    } catch (const nlohmann::json::exception& e) {
      throw InputError(where + ": damaged checkpoint (" + e.what() + ")");
    }
  } else {
    WriteFileAtomic(cfg_path, cfg_json.dump(2) + "\n");
  }
  res.best_model = run_dir / "best.pt";
  const ModelMeta meta = cfg.Meta();
  const double stride = 32;
  const size_t views = train.size() * cfg.train.views_per_sample;
  const int steps = static_cast<int>((views + cfg.train.batch - 1) / cfg.train.batch);
  const auto t_run = std::chrono::steady_clock::now();
  int images_done = 0;
  for (int epoch = start_epoch; epoch < cfg.train.epochs; ++epoch) {
    const auto t0 = std::chrono::steady_clock::now();
    model->train();
    std::vector<size_t> order(views);
    for (size_t i = 0; i < views; ++i) order[i] = i % train.size();
    std::shuffle(order.begin(), order.end(), rng);
    EpochLog e;
    e.epoch = epoch + 1;
    for (int step = 0; step < steps; ++step) {
      const double lr = LearningRate(cfg.train, epoch + static_cast<double>(step) / steps);
      for (auto& g : opt.param_groups()) static_cast<torch::optim::AdamOptions&>(g.options()).lr(lr);
      std::vector<cv::Mat> images;
      std::vector<std::vector<GraspRect>> truth;
      for (size_t k = step * cfg.train.batch; k < std::min(views, static_cast<size_t>(step + 1) * cfg.train.batch);
           ++k) {
        const TrainSample& ts = train[order[k]];
        TrainingView v = MakeTrainingView(ts.encoded, ts.positives, cfg.augment, &rng, ts.source);
        images.push_back(v.image);
        truth.push_back(std::move(v.rects));
      }
      const GraspNetOutput out = model->forward(EncodedToTensor(images));
      const LossParts parts = GraspLoss(out, truth, cfg.net, stride, cfg.loss);
      opt.zero_grad();
      parts.total.backward();
      opt.step();
      if (ema) {
        const double n = static_cast<double>(epoch) * steps + step;
        UpdateAverage(*ema, model, std::min(cfg.train.ema, (1 + n) / (10 + n)));
      }
      const double w = 1.0 / (step + 1);
      e.loss += (parts.total.item<double>() - e.loss) * w;
      e.coord += (parts.coord - e.coord) * w, e.confidence += (parts.confidence - e.confidence) * w;
      e.no_object += (parts.no_object - e.no_object) * w, e.angle += (parts.angle - e.angle) * w;
      e.intermediate += (parts.intermediate - e.intermediate) * w;
      e.lr = lr;
      images_done += static_cast<int>(images.size());
      if (progress) {
        TrainProgress p;
        p.epoch = epoch + 1, p.epochs = cfg.train.epochs, p.step = step + 1, p.steps = steps, p.loss = e.loss;
        const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_run).count();
        p.images_per_s = images_done / std::max(el, 1e-9);
        const double left = static_cast<double>(cfg.train.epochs - epoch) * views - (step + 1.0) * cfg.train.batch;
        p.eta_s = std::max(0.0, left) / std::max(p.images_per_s, 1e-9);
        progress(p);
      }
    }
    model->eval();
    GraspNet& judged = ema ? *ema : model;  // the weights that are validated and saved
    if (!val.empty()) {
      Detector det = MakeDetector(judged, meta);
      e.val_accuracy = TopOneAccuracy(det, val);
    }
    e.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    res.log.push_back(e);
    const bool better = val.empty() ? true : e.val_accuracy[0] > res.best_val_accuracy;
    if (better) {
      res.best_epoch = e.epoch;
      res.best_val_accuracy = e.val_accuracy[0];
      SaveModel(res.best_model, judged, meta);
    }
    std::ostringstream rng_text;
    rng_text << rng;
    const nlohmann::json state = {{"epoch", epoch + 1},          {"rng", rng_text.str()},
                                  {"log", LogToJson(res.log)},    {"best_epoch", res.best_epoch},
                                  {"best_val", res.best_val_accuracy}};
    SaveCheckpoint(ckpt, model, ema ? &*ema : nullptr, opt, state.dump());
    WriteTrainLog(run_dir, res.log);
    if (progress) {
      TrainProgress p;
      p.epoch = epoch + 1, p.epochs = cfg.train.epochs, p.step = steps, p.steps = steps, p.loss = e.loss;
      p.finished = &res.log.back();
      double mean_s = 0;
      for (const EpochLog& l : res.log) mean_s += l.seconds / res.log.size();
      p.eta_s = mean_s * (cfg.train.epochs - epoch - 1);
      progress(p);
    }
  }
  return res;
}

}  // namespace grasp::net
