// Data-parallel training over Gloo (trainer.h's ParallelOptions, distributed.h): two ranks (threads of this test,
// meeting through a rendezvous file) against one process with the same global batch.
#include <grasp/detect/net/trainer.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <random>
#include <thread>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <grasp/core/math.h>
#include <grasp/detect/net/detector.h>
#include <grasp/detect/net/grasp_net.h>
#include <grasp/detect/net/model_file.h>
#include "tests/net/bar_samples.h"
#include "tests/test_util.h"

namespace grasp::net {
namespace {

TrainConfig Config() {
  TrainConfig cfg;
  cfg.net.width = 0.125, cfg.net.rem_channels = 64;
  cfg.augment.crop_px = 360, cfg.augment.input_px = 96;
  cfg.train.epochs = 2, cfg.train.batch = 8, cfg.train.views_per_sample = 2, cfg.train.warmup_epochs = 0;
  cfg.train.threads = 1;
  return cfg;
}

// Each step's loss, from the running mean the progress reports (l_s = s m_s - (s - 1) m_{s-1} within an epoch).
struct StepLosses {
  std::vector<double> loss;
  double mean = 0;
  int step = 0;
  void operator()(const TrainProgress& p) {
    if (p.finished) return;
    if (p.step == 1) mean = 0, step = 0;
    loss.push_back(p.step * p.loss - step * mean);
    mean = p.loss, step = p.step;
  }
};

float MaxOutputDiff(const std::filesystem::path& a, const std::filesystem::path& b, float* scale) {
  Detector da = Detector::Load(a), db = Detector::Load(b);
  torch::NoGradGuard ng;
  torch::manual_seed(3);
  const torch::Tensor x = torch::rand({1, 3, 96, 96});
  const torch::Tensor ya = DetectorModel(da)->forward(x).final, yb = DetectorModel(db)->forward(x).final;
  *scale = ya.abs().max().item<float>();
  return (ya - yb).abs().max().item<float>();
}

// The tolerance: two ranks train on the same global batch as one process, with BatchNorm synchronised over the
// ranks, so only the order of floating-point sums differs (the ranks' halves summed, float64 statistics): measured
// here, steps 1-2 agree to 6 digits and step 6 within 0.07 %; 0.5 % per step bounds it with room. The models at the
// end agree to 0.1 % of the output's scale (measured 0.00027 of 0.31; the bound: 5 %).
TEST(ParallelTrain, TwoRanksTrainAsOneProcessWithTheSameGlobalBatch) {
  test::TempDir one, two;
  const TrainConfig cfg = Config();
  const auto train = BarSamples(10, 1);  // 20 views an epoch: steps of 8, 8 and 4 images
  StepLosses single, parallel;
  Train(cfg, train, {}, one.path(), false, std::ref(single));
  ParallelOptions p0{2, 0, (two / "rendezvous").string()}, p1 = p0;
  p1.rank = 1;
  const std::filesystem::path run = two / "run";
  std::exception_ptr rank1_error;
  std::thread rank1([&] {
    try {
      Train(cfg, train, {}, run, false, {}, p1);
    } catch (...) {
      rank1_error = std::current_exception();
    }
  });
  Train(cfg, train, {}, run, false, std::ref(parallel), p0);
  rank1.join();
  ASSERT_FALSE(rank1_error);
  ASSERT_EQ(parallel.loss.size(), single.loss.size());
  ASSERT_EQ(single.loss.size(), 6u);
  for (size_t s = 0; s < single.loss.size(); ++s)
    std::cerr << "step " << s << ": one process " << single.loss[s] << ", two ranks " << parallel.loss[s] << "\n";
  for (size_t s = 0; s < single.loss.size(); ++s)
    EXPECT_NEAR(parallel.loss[s], single.loss[s], 0.005 * single.loss[s]) << "step " << s;
  // Only rank 0 wrote the run folder; its model is close to one process's.
  for (const char* f : {"config.json", "last.pt", "best.pt", "log.csv"})
    EXPECT_TRUE(std::filesystem::exists(run / f)) << f;
  float scale = 0;
  const float diff = MaxOutputDiff(one / "best.pt", run / "best.pt", &scale);
  std::cerr << "models: largest output difference " << diff << " of a scale " << scale << "\n";
  EXPECT_LT(diff, 0.05 * scale);
  // The parallel run's checkpoint resumes in one process (a third epoch).
  TrainConfig more = cfg;
  more.train.epochs = 3;
  EXPECT_THROW(Train(more, train, {}, run, true), InputError);  // another config than the run's
  const TrainResult r = Train(cfg, train, {}, run, true);
  EXPECT_EQ(r.log.size(), 2u);
}

// Both ranks take the same steps, BatchNorm synchronised or each rank's own (--local-batch-norm, the running
// statistics averaged): the same batch loss on both; rank 1 writes nothing.
TEST(ParallelTrain, TheRanksTakeTheSameSteps) {
  for (const bool local : {false, true}) {
    test::TempDir dir;
    TrainConfig cfg = Config();
    cfg.train.epochs = 1;
    const auto train = BarSamples(6, 2);
    ParallelOptions p0{2, 0, (dir / "rendezvous").string()};
    p0.local_batch_norm = local;
    ParallelOptions p1 = p0;
    p1.rank = 1;
    TrainResult r1;
    std::thread rank1([&] { r1 = Train(cfg, train, {}, dir / "rank1", false, {}, p1); });
    const TrainResult r0 = Train(cfg, train, {}, dir / "rank0", false, {}, p0);
    rank1.join();
    EXPECT_FALSE(std::filesystem::exists(dir / "rank1"));
    ASSERT_EQ(r0.log.size(), 1u);
    ASSERT_EQ(r1.log.size(), 1u);
    EXPECT_DOUBLE_EQ(r0.log[0].loss, r1.log[0].loss) << (local ? "local" : "synchronised") << " BatchNorm";
  }
}

TEST(ParallelTrain, OptionsNameWhatIsWrong) {
  const auto msg = [](ParallelOptions p) {
    try {
      p.Check();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(msg({0, 0, "f"}).find("--world-size"), std::string::npos);
  EXPECT_NE(msg({2, 2, "f"}).find("--rank"), std::string::npos);
  EXPECT_NE(msg({2, 1, ""}).find("--rendezvous"), std::string::npos);
  EXPECT_EQ(msg({1, 0, ""}), "");
}

}  // namespace
}  // namespace grasp::net
