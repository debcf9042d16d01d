#include <grasp/detect/net/trainer.h>
#include <grasp/detect/net/distributed.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <mutex>
#include <optional>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include <grasp/core/image_io.h>
#include <grasp/core/io_util.h>
#include <grasp/core/json_io.h>
#include <grasp/core/math.h>
#include <grasp/core/plot.h>
#include <grasp/detect/net/checkpoint.h>
#include <grasp/detect/net/config_io.h>
#include <grasp/detect/net/darknet.h>
#include <grasp/detect/net/grasp_loss.h>
#include <grasp/detect/net/grasp_net.h>
#include <grasp/detect/net/model_file.h>
#include <grasp/detect/net/trainer_io.h>

namespace grasp::net {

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
                  const std::function<void(const TrainProgress&)>& progress_in, const ParallelOptions& parallel) {
  cfg.Check();
  parallel.Check();
  if (train.empty()) throw InputError("training set is empty");
  // Data-parallel: rank 0 (the lead) validates, reports progress and writes the run folder; every rank steps alike.
  std::unique_ptr<Collective> comm;
  if (parallel.world_size > 1) comm = std::make_unique<Collective>(parallel);
  // BatchNorm over every process's images (synchronised), or over each process's own with the running statistics
  // averaged after every step.
  const SyncBatchNormScope sync_bn(parallel.local_batch_norm ? nullptr : comm.get());
  const bool lead = parallel.rank == 0;
  const std::function<void(const TrainProgress&)> progress = lead ? progress_in : nullptr;
  if (lead) CreateOutputFolder(run_dir);
  const std::filesystem::path ckpt = run_dir / "last.pt", cfg_path = run_dir / "config.json";
  const nlohmann::json cfg_json = ToJson(cfg);
  torch::set_num_threads(cfg.train.threads);
  // libtorch's generator is the process's: two runs in one process (ranks in threads) draw their initial weights
  // one after the other, each from its seed.
  static std::mutex init_mutex;
  std::unique_lock<std::mutex> init_lock(init_mutex);
  torch::manual_seed(cfg.train.seed);
  GraspNet model(cfg.net);
  init_lock.unlock();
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
    if (!resume)
      throw InputError(ckpt.string() +
                       ": the run folder already holds a checkpoint (resume it, or start another run folder)");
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
  } else if (lead) {
    WriteFileAtomic(cfg_path, cfg_json.dump(2) + "\n");
  }
  if (comm) {  // one model on every process: rank 0's initialisation, fine-tuning start or checkpoint
    ShareLeadsModel(*comm, *model);
    if (ema) ShareLeadsModel(*comm, **ema);
  }
  if (lead) res.best_model = run_dir / "best.pt";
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
      // The step's global batch [b0, b1); this process trains on its share [s0, s1) of it (all of it alone). The
      // others' views are skipped with the same draws, so that each process's generator stays where one process's
      // would be.
      const size_t b0 = step * cfg.train.batch, b1 = std::min(views, static_cast<size_t>(step + 1) * cfg.train.batch);
      const size_t n = b1 - b0, s0 = b0 + n * parallel.rank / parallel.world_size,
                   s1 = b0 + n * (parallel.rank + 1) / parallel.world_size;
      for (size_t k = b0; k < b1; ++k) {
        if (k < s0 || k >= s1) {
          SkipTrainingView(cfg.augment, &rng);
          continue;
        }
        const TrainSample& ts = train[order[k]];
        TrainingView v = MakeTrainingView(ts.encoded, ts.positives, cfg.augment, &rng, ts.source);
        images.push_back(v.image);
        truth.push_back(std::move(v.rects));
      }
      LossParts parts;
      opt.zero_grad();
      // This process's share of the batch weighs its mean-per-image loss (so its gradient); the sums over the
      // processes are the batch's.
      const double share = static_cast<double>(s1 - s0) / n;
      if (!images.empty()) {
        const GraspNetOutput out = model->forward(EncodedToTensor(images));
        parts = GraspLoss(out, truth, cfg.net, stride, cfg.loss);
        (comm ? parts.total * share : parts.total).backward();
      }
      double step_loss = images.empty() ? 0.0 : parts.total.item<double>();
      if (comm) {
        SumGradients(*comm, model->parameters());
        torch::Tensor l =
            torch::tensor({step_loss, parts.coord, parts.confidence, parts.no_object, parts.angle, parts.intermediate},
                          torch::kFloat64) *
            share;
        comm->SumInPlace(l);
        step_loss = l[0].item<double>();
        parts.coord = l[1].item<double>(), parts.confidence = l[2].item<double>();
        parts.no_object = l[3].item<double>(), parts.angle = l[4].item<double>();
        parts.intermediate = l[5].item<double>();
      }
      opt.step();
      if (comm && parallel.local_batch_norm) AverageBuffers(*comm, *model);
      if (ema) {
        const double n = static_cast<double>(epoch) * steps + step;
        UpdateAverage(*ema, model, std::min(cfg.train.ema, (1 + n) / (10 + n)));
      }
      const double w = 1.0 / (step + 1);
      e.loss += (step_loss - e.loss) * w;
      e.coord += (parts.coord - e.coord) * w, e.confidence += (parts.confidence - e.confidence) * w;
      e.no_object += (parts.no_object - e.no_object) * w, e.angle += (parts.angle - e.angle) * w;
      e.intermediate += (parts.intermediate - e.intermediate) * w;
      e.lr = lr;
      images_done += static_cast<int>(n);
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
    if (!val.empty() && lead) {
      Detector det = MakeDetector(judged, meta);
      e.val_accuracy = TopOneAccuracy(det, val);
    }
    e.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    res.log.push_back(e);
    if (!lead) continue;  // the lead validates and writes the run folder
    const bool better = val.empty() ? true : e.val_accuracy[0] > res.best_val_accuracy;
    if (better) {
      res.best_epoch = e.epoch;
      res.best_val_accuracy = e.val_accuracy[0];
      SaveModel(res.best_model, judged, meta);
    }
    std::ostringstream rng_text;
    rng_text << rng;
    const nlohmann::json state = {{"epoch", epoch + 1},
                                  {"rng", rng_text.str()},
                                  {"log", LogToJson(res.log)},
                                  {"best_epoch", res.best_epoch},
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
  if (comm) comm->Barrier();  // every rank ends once the lead has written the last checkpoint
  return res;
}

}  // namespace grasp::net
