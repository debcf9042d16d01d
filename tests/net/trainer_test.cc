#include <grasp/detect/net/trainer.h>
#include <grasp/detect/net/trainer_io.h>

#include <fstream>
#include <sstream>

#include <zlib.h>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <grasp/core/io_util.h>
#include <grasp/core/math.h>
#include <grasp/detect/net/darknet.h>
#include <grasp/detect/net/grasp_loss.h>
#include <grasp/detect/net/grasp_net.h>
#include <grasp/detect/net/model_file.h>
#include <grasp/detect/net/config_io.h>
#include <grasp/detect/net/study.h>
#include "tests/net/bar_samples.h"
#include "tests/test_util.h"

namespace grasp::net {
namespace {

GraspNetConfig Tiny(AngleHead head = AngleHead::kCls, bool rem = true) {
  GraspNetConfig c;
  c.width = 0.125;
  c.angle_head = head;
  c.rem = rem;
  c.rem_channels = 64;
  return c;
}

// A fixed batch of two 64 x 64 inputs (grid 2 x 2) with three ground truths.
struct TinyBatch {
  torch::Tensor x;
  std::vector<std::vector<GraspRect>> truth;
};
TinyBatch MakeBatch() {
  torch::manual_seed(11);
  TinyBatch b;
  b.x = torch::rand({2, 3, 64, 64});
  b.truth = {{{10, 12, 0.5, 50, 20, 1}, {45, 40, 2.0, 40, 15, 1}}, {{30, 20, 1.2, 70, 25, 1}}};
  return b;
}

class OverfitTest : public ::testing::TestWithParam<std::pair<AngleHead, bool>> {};

TEST_P(OverfitTest, LossFallsByNinetyPercentOnAFixedBatch) {
  torch::set_num_threads(2);
  torch::manual_seed(0);
  const GraspNetConfig cfg = Tiny(GetParam().first, GetParam().second);
  GraspNet model(cfg);
  model->train();
  torch::optim::Adam opt(model->parameters(), torch::optim::AdamOptions(1e-2));
  const TinyBatch b = MakeBatch();
  double first = 0, last = 0;
  for (int step = 0; step < 120; ++step) {
    const LossParts p = GraspLoss(model->forward(b.x), b.truth, cfg, 32);
    if (step == 0) first = p.total.item<double>();
    last = p.total.item<double>();
    EXPECT_EQ(p.assigned, 3);
    opt.zero_grad();
    p.total.backward();
    opt.step();
  }
  EXPECT_LT(last, 0.1 * first) << "first " << first << " last " << last;
}

INSTANTIATE_TEST_SUITE_P(Heads, OverfitTest,
                         ::testing::Values(std::make_pair(AngleHead::kCls, true),
                                           std::make_pair(AngleHead::kReg, false),
                                           std::make_pair(AngleHead::kRot, false)));

TEST(GraspLoss, DecodedTruthHasNoCoordinateOrAngleError) {
  // Set the head's outputs by hand so that the decoded rectangle equals the ground truth: coordinate terms vanish
  // and z^g is 1.
  const GraspNetConfig cfg = Tiny(AngleHead::kReg, false);
  const GraspRect g{40, 20, kPi / 3, 1.99 * 32 * std::exp(0.2), 1.99 * 32 * std::exp(-0.1), 1};
  torch::Tensor f = torch::full({1, 1, 6, 2, 2}, -20.0);
  auto logit = [](double p) { return std::log(p / (1 - p)); };
  // Cell (i, j) = (1, 0): x = 40 / 32 = 1.25 -> sigmoid 0.25; y = 20 / 32 = 0.625.
  f[0][0][0][0][1] = logit(0.25);
  f[0][0][1][0][1] = logit(0.625);
  f[0][0][2][0][1] = 0.2;
  f[0][0][3][0][1] = -0.1;
  f[0][0][4][0][1] = 20.0;              // z = 1
  f[0][0][5][0][1] = logit(1.0 / 3.0);  // theta = pi * sigmoid = pi / 3
  GraspNetOutput out;
  out.final = f;
  const LossParts p = GraspLoss(out, {{g}}, cfg, 32);
  EXPECT_LT(p.coord, 1e-8);
  EXPECT_LT(p.angle, 1e-8);
  EXPECT_LT(p.confidence, 1e-6);  // z = 1 = IoU
  EXPECT_LT(p.no_object, 1e-6);   // every other z is sigmoid(-20)
  const std::vector<GraspRect> d = DecodeGrasps(out, 0, cfg, 32);
  ASSERT_EQ(d.size(), 4u);
  const GraspRect& best = *std::max_element(d.begin(), d.end(), [](auto& a, auto& b) { return a.score < b.score; });
  EXPECT_NEAR(best.x, g.x, 1e-3);
  EXPECT_NEAR(best.y, g.y, 1e-3);
  EXPECT_NEAR(best.w, g.w, 1e-3);
  EXPECT_NEAR(best.theta, g.theta, 1e-5);
}

TEST(Model, SavedAndReloadedGivesIdenticalOutputs) {
  test::TempDir tmp;
  torch::manual_seed(5);
  ModelMeta meta;
  meta.net = Tiny();
  GraspNet model(meta.net);
  // A few training steps so batch-norm statistics are not the defaults.
  model->train();
  const TinyBatch b = MakeBatch();
  for (int i = 0; i < 3; ++i) model->forward(b.x);
  model->eval();
  SaveModel(tmp / "m.pt", model, meta);
  ModelMeta back;
  GraspNet loaded = LoadModel(tmp / "m.pt", &back);
  loaded->eval();
  EXPECT_EQ(ToJson(back), ToJson(meta));
  torch::NoGradGuard ng;
  const GraspNetOutput a = model->forward(b.x), c = loaded->forward(b.x);
  EXPECT_TRUE(torch::equal(a.final, c.final));
  EXPECT_TRUE(torch::equal(a.intermediate, c.intermediate));
}

TEST(Model, CorruptedTruncatedOrMismatchedFilesGiveClearErrors) {
  test::TempDir tmp;
  ModelMeta meta;
  meta.net = Tiny();
  GraspNet model(meta.net);
  SaveModel(tmp / "m.pt", model, meta);
  const auto expect_error = [](const std::filesystem::path& p, const std::string& part) {
    ModelMeta m;
    try {
      LoadModel(p, &m);
      ADD_FAILURE() << p << " loaded";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  };
  expect_error(tmp / "missing.pt", "not found");
  {
    std::ifstream in(tmp / "m.pt", std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    std::ofstream(tmp / "half.pt", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
    std::ofstream(tmp / "junk.pt", std::ios::binary) << "this is not a model";
  }
  expect_error(tmp / "half.pt", "model archive");
  expect_error(tmp / "junk.pt", "model archive");
  // A model archive whose parameters belong to another configuration.
  ModelMeta other = meta;
  other.net.width = 0.25;
  GraspNet wide(other.net);
  torch::serialize::OutputArchive ar;
  wide->save(ar);
  ar.write("grasp_config", c10::IValue(ToJson(meta).dump()));
  ar.save_to((tmp / "mismatch.pt").string());
  expect_error(tmp / "mismatch.pt", "do not fit");
  // An archive libtorch reads but grasp train does not write: the same network and config, one entry more.
  GraspNet same(meta.net);
  torch::serialize::OutputArchive extra;
  same->save(extra);
  extra.write("grasp_config", c10::IValue(ToJson(meta).dump()));
  extra.write("note", c10::IValue(std::string("written by hand")));
  extra.save_to((tmp / "extra.pt").string());
  expect_error(tmp / "extra.pt", "not a model archive written by grasp train");
  // A deflated entry (one of the TorchScript sources under code/, whose damage crashed libtorch's parser) with one
  // byte changed: refused before libtorch sees it.
  {
    std::ifstream in(tmp / "m.pt", std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    const auto le16 = [&](size_t at) {
      return static_cast<unsigned char>(bytes[at]) | static_cast<unsigned char>(bytes[at + 1]) << 8;
    };
    const std::string local_header("PK\x03\x04");
    size_t changed = 0;
    for (size_t at = bytes.find(local_header); at != std::string::npos && !changed;
         at = bytes.find(local_header, at + 4))
      if (le16(at + 8) == 8) {
        const size_t data = at + 30 + le16(at + 26) + le16(at + 28);
        bytes[data + 3] = static_cast<char>(bytes[data + 3] ^ 0x20);
        changed = data + 3;
      }
    ASSERT_NE(changed, 0u) << "the archive holds no deflated entry";
    std::ofstream(tmp / "deflated.pt", std::ios::binary) << bytes;
  }
  expect_error(tmp / "deflated.pt", "not a readable model archive");
  // A deflated entry claiming 2 GB (found by fuzzing: the loader inflated it into a buffer of that size, 5 s under
  // AddressSanitizer): refused on its size, which is not the reference archive's, before anything is inflated.
  {
    std::ifstream in(tmp / "m.pt", std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    const auto le16 = [&](size_t at) {
      return static_cast<unsigned char>(bytes[at]) | static_cast<unsigned char>(bytes[at + 1]) << 8;
    };
    const auto set32 = [&](size_t at, uint32_t v) {
      for (int i = 0; i < 4; ++i) bytes[at + i] = static_cast<char>((v >> (8 * i)) & 0xFF);
    };
    const std::string central("PK\x01\x02");
    bool claimed = false;
    for (size_t at = bytes.find(central); at != std::string::npos && !claimed; at = bytes.find(central, at + 4))
      if (le16(at + 10) == 8) {
        const size_t local = static_cast<size_t>(le16(at + 42)) | static_cast<size_t>(le16(at + 44)) << 16;
        set32(at + 24, 0x7FFFFFF0);
        set32(local + 22, 0x7FFFFFF0);
        claimed = true;
      }
    ASSERT_TRUE(claimed) << "the archive holds no deflated entry";
    std::ofstream(tmp / "claims.pt", std::ios::binary) << bytes;
  }
  expect_error(tmp / "claims.pt", "not a model archive written by grasp train");
}

TEST(TrainConfig, RoundTripsAndRejectsUnknownKeysAndBadValues) {
  TrainConfig c;
  c.net.angle_head = AngleHead::kRot;
  c.train.epochs = 7;
  const TrainConfig back = TrainConfigFromJson(ToJson(c), "cfg");
  EXPECT_EQ(ToJson(back), ToJson(c));
  nlohmann::json j = ToJson(c);
  j["train"]["epochs_"] = 3;
  EXPECT_THROW(TrainConfigFromJson(j, "cfg"), InputError);
  j = ToJson(c);
  j["net"]["angle_head"] = "polar";
  EXPECT_THROW(TrainConfigFromJson(j, "cfg"), InputError);
  j = ToJson(c);
  EXPECT_FALSE(j["train"].contains("ema"));                       // off: not written, so older run folders still resume
  EXPECT_FALSE(j["data"].contains("px_per_m"));                   // Cornell's (the default): not written either
  EXPECT_DOUBLE_EQ(c.Meta().train_px_per_m, kCornellPixelsPerM);  // what the run's model files record
  j["data"]["px_per_m"] = 1303.0;
  EXPECT_EQ(TrainConfigFromJson(j, "cfg").Meta().train_px_per_m, 1303.0);
  j["data"]["px_per_m"] = 0;
  EXPECT_THROW(TrainConfigFromJson(j, "cfg"), InputError);
  j = ToJson(c);
  c.train.ema = 0.99;
  EXPECT_EQ(TrainConfigFromJson(ToJson(c), "cfg").train.ema, 0.99);
  j = ToJson(c);
  j["train"]["ema"] = 1.0;
  EXPECT_THROW(TrainConfigFromJson(j, "cfg"), InputError);
  c.train.ema = 0;
  j = ToJson(c);
  j["augment"]["input_px"] = 300;
  try {
    TrainConfigFromJson(j, "cfg.json");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("input_px"), std::string::npos) << e.what();
  }
}

// An RGB-only view (a supplement sample) is encoded at the original frame's scale (224 -> 320 px), with the
// no-depth value, and its labels scaled alike; fine-tuning starts from train.init's weights.
TEST(Train, RgbOnlyViewsAndFineTuning) {
  test::TempDir tmp;
  const auto dir = tmp.path() / "sup";
  std::filesystem::create_directories(dir / "images");
  std::filesystem::create_directories(dir / "annotations");
  cv::Mat img(224, 224, CV_8UC3, cv::Scalar(40, 120, 200));
  img(cv::Rect(0, 0, 10, 10)).setTo(cv::Scalar(0, 0, 0));  // fill outside a turned frame
  cv::imwrite((dir / "images" / "pcd0007r_preprocessed_1.png").string(), img);
  std::ofstream(dir / "annotations" / "pcd0007r_preprocessed_1.txt") << "10 100 100 128 110\n";
  const Dataset ds = LoadDataset(dir);
  ASSERT_EQ(ds.samples.size(), 1u);
  const TrainSample t = EncodeSample(ds.samples[0], RgbdEncodingOptions{});
  EXPECT_EQ(t.encoded.size(), cv::Size(320, 320));
  EXPECT_TRUE(t.source.fill_no_image);
  const cv::Vec3b px = t.encoded.at<cv::Vec3b>(200, 200);
  EXPECT_EQ(px[0], 200);  // R
  EXPECT_EQ(px[1], 120);  // G
  EXPECT_EQ(px[2], 128);  // D: no depth (0.5)
  EXPECT_EQ(t.encoded.at<cv::Vec3b>(2, 2)[0], 0);
  ASSERT_EQ(t.positives.size(), 1u);
  EXPECT_NEAR(t.positives[0].x, 114 / 0.7, 1e-9);
  EXPECT_NEAR(t.positives[0].w, 28 / 0.7, 1e-9);
  // Fine-tuning: epoch 0 of a run with train.init starts from the saved weights.
  TrainConfig cfg;
  cfg.net = Tiny();
  cfg.augment.crop_px = 360, cfg.augment.input_px = 96;
  cfg.train.epochs = 1, cfg.train.batch = 2, cfg.train.views_per_sample = 1, cfg.train.warmup_epochs = 0;
  const auto train = BarSamples(2, 3);
  const TrainResult first = Train(cfg, train, {}, tmp.path() / "a", false);
  TrainConfig ft = cfg;
  ft.train.init = (tmp.path() / "a" / "best.pt").string();
  ft.train.lr = 1e-12;  // (almost) no step: the result is the initial weights
  const TrainResult second = Train(ft, train, {}, tmp.path() / "b", false);
  ModelMeta ma, mb;
  GraspNet a = LoadModel(first.best_model, &ma), b = LoadModel(second.best_model, &mb);
  const auto pa = a->named_parameters(true), pb = b->named_parameters(true);
  double max_diff = 0;
  for (const auto& kv : pa) max_diff = std::max(max_diff, (kv.value() - pb[kv.key()]).abs().max().item<double>());
  EXPECT_LT(max_diff, 1e-6);
  // ...while a run from scratch with another seed starts elsewhere.
  TrainConfig scratch = cfg;
  scratch.train.seed = 5;
  scratch.train.lr = 1e-12;
  const TrainResult third = Train(scratch, train, {}, tmp.path() / "s", false);
  ModelMeta mc;
  GraspNet c = LoadModel(third.best_model, &mc);
  const auto pc = c->named_parameters(true);
  double diff_scratch = 0;
  for (const auto& kv : pa)
    diff_scratch = std::max(diff_scratch, (kv.value() - pc[kv.key()]).abs().max().item<double>());
  EXPECT_GT(diff_scratch, 1e-3);
  // A model of another shape is refused, naming the file.
  TrainConfig other = ft;
  other.net.rem = !other.net.rem;
  try {
    Train(other, train, {}, tmp.path() / "c", false);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("best.pt"), std::string::npos) << e.what();
  }
  // The config keys round trip and are checked.
  TrainConfig with = ft;
  with.datasets = {{"x/sup", DatasetKind::kCornellSupplement}};
  with.augment.depth_dropout = 0.3;
  EXPECT_EQ(ToJson(TrainConfigFromJson(ToJson(with), "cfg")), ToJson(with));
  nlohmann::json bad = ToJson(with);
  bad["data"]["datasets"][0]["kind"] = "kinect";
  EXPECT_THROW(TrainConfigFromJson(bad, "cfg"), InputError);
}

TEST(Train, WritesItsRunFolderAndResumesWhereItStopped) {
  test::TempDir tmp;
  TrainConfig cfg;
  cfg.net = Tiny();
  cfg.augment.crop_px = 360, cfg.augment.input_px = 96;
  cfg.train.epochs = 2, cfg.train.batch = 4, cfg.train.views_per_sample = 1, cfg.train.warmup_epochs = 0;
  const auto train = BarSamples(4, 1), val = BarSamples(2, 2);
  int progress_calls = 0, finished = 0;
  const TrainResult r = Train(cfg, train, val, tmp.path(), false, [&](const TrainProgress& p) {
    ++progress_calls;
    finished += p.finished != nullptr;
    EXPECT_GE(p.eta_s, 0);
  });
  EXPECT_EQ(r.log.size(), 2u);
  EXPECT_EQ(finished, 2);
  EXPECT_GE(progress_calls, 4);
  for (const char* f : {"config.json", "last.pt", "best.pt", "log.csv", "val_accuracy.png"})
    EXPECT_TRUE(std::filesystem::exists(tmp / f)) << f;
  EXPECT_GE(r.log[0].val_accuracy[0], 0.0);
  // Without --resume an existing run is refused; with it, a longer run continues from epoch 2.
  cfg.train.epochs = 3;
  EXPECT_THROW(Train(cfg, train, val, tmp.path(), false), InputError);
  EXPECT_THROW(Train(cfg, train, val, tmp.path(), true), InputError);  // config differs (epochs)
  cfg.train.epochs = 2;
  const TrainResult again = Train(cfg, train, val, tmp.path(), true);
  EXPECT_EQ(again.log.size(), 2u);  // nothing left to do
  EXPECT_EQ(again.log[1].loss, r.log[1].loss);
  // The best model loads and detects on a whole frame, always giving at least one grasp.
  Detector det = Detector::Load(r.best_model);
  const Detection d = det.DetectEncoded(train[0].encoded);
  ASSERT_FALSE(d.ranked.empty());
  EXPECT_GE(d.ranked[0].x, 0);
  EXPECT_LT(d.ranked[0].x, 640);
}

// With a weight average, an interrupted run resumes to the same model as an uninterrupted one (the average is part
// of the checkpoint), and what is saved is the average, not the raw weights. No validation part: best.pt is the
// last epoch's.
TEST(Train, WeightAverageIsCheckpointedAndIsWhatGetsSaved) {
  test::TempDir whole, cut, raw_dir;
  TrainConfig cfg;
  cfg.net = Tiny();
  cfg.augment.crop_px = 360, cfg.augment.input_px = 96;
  cfg.train.epochs = 2, cfg.train.batch = 2, cfg.train.views_per_sample = 4, cfg.train.warmup_epochs = 0;
  cfg.train.threads = 1;
  cfg.train.ema = 0.9;  // 8 steps an epoch: decay 0.1 ... 0.6, so the average lags the weights visibly
  const auto train = BarSamples(4, 1);
  const TrainResult a = Train(cfg, train, {}, whole.path(), false);
  struct Stop {};
  EXPECT_THROW(Train(cfg, train, {}, cut.path(), false,
                     [](const TrainProgress& p) {
                       if (p.finished) throw Stop{};
                     }),
               Stop);
  const TrainResult b = Train(cfg, train, {}, cut.path(), true);
  ASSERT_EQ(b.log.size(), 2u);
  cfg.train.ema = 0;
  const TrainResult d = Train(cfg, train, {}, raw_dir.path(), false);
  EXPECT_NEAR(b.log[1].loss, a.log[1].loss, 1e-4 * std::abs(a.log[1].loss));
  EXPECT_NEAR(d.log[1].loss, a.log[1].loss, 1e-4 * std::abs(a.log[1].loss));  // the average does not train
  Detector avg = Detector::Load(a.best_model), resumed = Detector::Load(b.best_model),
           raw = Detector::Load(d.best_model);
  torch::NoGradGuard ng;
  const torch::Tensor x = torch::rand({1, 3, 96, 96});
  const torch::Tensor ya = DetectorModel(avg)->forward(x).final;
  const float resumed_diff = (DetectorModel(resumed)->forward(x).final - ya).abs().max().item<float>();
  const float raw_diff = (DetectorModel(raw)->forward(x).final - ya).abs().max().item<float>();
  EXPECT_LT(resumed_diff, 1e-3 * ya.abs().max().item<float>());
  EXPECT_GT(raw_diff, 100 * resumed_diff + 1e-4);
}

// A damaged checkpoint is an InputError naming it, never handed to libtorch (checkpoint.h): cut short, a changed
// byte in a deflated entry, another configuration's checkpoint, one of grasp train before 2026-12-21 (Adam's own
// serialisation), or the right structure with a changed byte outside the training state. The undamaged file
// still resumes.
TEST(Train, ADamagedCheckpointIsAnErrorNamingIt) {
  test::TempDir tmp, other_run;
  TrainConfig cfg;
  cfg.net = Tiny();
  cfg.augment.crop_px = 360, cfg.augment.input_px = 96;
  cfg.train.epochs = 1, cfg.train.batch = 4, cfg.train.views_per_sample = 1, cfg.train.warmup_epochs = 0;
  cfg.train.threads = 1;
  const auto train = BarSamples(4, 1);
  Train(cfg, train, {}, tmp.path(), false);
  const std::filesystem::path ckpt = tmp / "last.pt";
  const std::string good = ReadTextFile(ckpt);
  const auto expect_refused = [&](const std::string& bytes, const std::string& part) {
    std::ofstream(ckpt, std::ios::binary | std::ios::trunc) << bytes;
    try {
      Train(cfg, train, {}, tmp.path(), true);
      ADD_FAILURE() << "resumed from a checkpoint that should be refused (" << part << ")";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(ckpt.string() + ": "), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  };
  expect_refused(good.substr(0, good.size() / 2), "not a readable checkpoint");
  const auto le16 = [](const std::string& b, size_t at) {
    return static_cast<size_t>(static_cast<unsigned char>(b[at]) | static_cast<unsigned char>(b[at + 1]) << 8);
  };
  {  // one byte of a deflated entry (a TorchScript source under code/)
    std::string b = good;
    const std::string local_header("PK\x03\x04");
    bool changed = false;
    for (size_t at = b.find(local_header); at != std::string::npos && !changed; at = b.find(local_header, at + 4))
      if (le16(b, at + 8) == 8) {
        const size_t data = at + 30 + le16(b, at + 26) + le16(b, at + 28);
        b[data + 3] = static_cast<char>(b[data + 3] ^ 0x20);
        changed = true;
      }
    ASSERT_TRUE(changed) << "the checkpoint holds no deflated entry";
    expect_refused(b, "not a readable checkpoint");
  }
  {  // data.pkl changed outside the state string, its CRC-32 made to match (as a fuzzer would): not what grasp
     // train writes
    std::string b = good;
    size_t central = std::string::npos;
    for (size_t at = b.find("PK\x01\x02"); at != std::string::npos; at = b.find("PK\x01\x02", at + 4)) {
      const std::string n = b.substr(at + 46, le16(b, at + 28));
      if (n.size() >= 9 && n.compare(n.size() - 9, 9, "/data.pkl") == 0) central = at;
    }
    ASSERT_NE(central, std::string::npos);
    const size_t local = le16(b, central + 42) | le16(b, central + 44) << 16;
    const size_t data = local + 30 + le16(b, local + 26) + le16(b, local + 28);
    const size_t size = le16(b, central + 24) | le16(b, central + 26) << 16;
    b[data + 2] = static_cast<char>(b[data + 2] ^ 0x01);  // inside the pickle's first ops, before any string
    const uint32_t crc = static_cast<uint32_t>(crc32(0, reinterpret_cast<const Bytef*>(b.data() + data), size));
    for (int i = 0; i < 4; ++i) {
      b[central + 16 + i] = static_cast<char>((crc >> (8 * i)) & 0xFF);
      b[local + 14 + i] = static_cast<char>((crc >> (8 * i)) & 0xFF);
    }
    expect_refused(b, "not a checkpoint written by grasp train");
  }
  {  // another configuration's checkpoint (a wider network) in this run folder
    TrainConfig wide = cfg;
    wide.net.width = 0.25;
    Train(wide, train, {}, other_run.path(), false);
    expect_refused(ReadTextFile(other_run / "last.pt"), "do not fit");
  }
  {  // the format of grasp train before 2026-12-21: Adam's own serialisation
    GraspNet model(cfg.net);
    torch::optim::Adam opt(model->parameters(), torch::optim::AdamOptions(1e-3));
    torch::serialize::OutputArchive ar, m, o;
    model->save(m);
    opt.save(o);
    ar.write("model", m);
    ar.write("optimizer", o);
    ar.write("state", c10::IValue(std::string("{}")));
    std::ostringstream out;
    ar.save_to(out);
    expect_refused(out.str(), "before 2026-12-21");
  }
  std::ofstream(ckpt, std::ios::binary | std::ios::trunc) << good;
  EXPECT_EQ(Train(cfg, train, {}, tmp.path(), true).log.size(), 1u);
}

TEST(TrainConfig, WritesFormatAndResumesARunFolderWrittenWithTheOldSchemaKey) {
  test::TempDir tmp;
  TrainConfig cfg;
  cfg.net = Tiny();
  cfg.augment.crop_px = 360, cfg.augment.input_px = 96;
  cfg.train.epochs = 1, cfg.train.batch = 4, cfg.train.views_per_sample = 1, cfg.train.warmup_epochs = 0;
  const nlohmann::json j = ToJson(cfg);
  EXPECT_EQ(j.at("format"), "grasp-train/1");
  EXPECT_FALSE(j.contains("schema"));
  nlohmann::json old = j;
  old.erase("format");
  old["schema"] = "grasp-train/1";
  EXPECT_EQ(ToJson(TrainConfigFromJson(old, "cfg")), j);
  nlohmann::json other = j;
  other["format"] = "grasp-train/9";
  EXPECT_THROW(TrainConfigFromJson(other, "cfg"), InputError);
  const auto train = BarSamples(4, 1);
  const TrainResult first = Train(cfg, train, {}, tmp.path(), false);
  // The run folder as a build before "format" wrote it: resuming must still accept it.
  WriteFileAtomic(tmp.path() / "config.json", old.dump(2) + "\n");
  const TrainResult again = Train(cfg, train, {}, tmp.path(), true);
  EXPECT_EQ(again.log.size(), first.log.size());
  // The log reads back by column names.
  const std::vector<EpochLog> log = ReadTrainLog(tmp.path() / "log.csv");
  ASSERT_EQ(log.size(), 1u);
  EXPECT_EQ(log[0].epoch, 1);
  EXPECT_NEAR(log[0].loss, first.log[0].loss, 1e-4 * std::max(1.0, first.log[0].loss));
  EXPECT_EQ(log[0].val_accuracy[0], -1);  // no validation part: empty cells
}

}  // namespace
}  // namespace grasp::net
