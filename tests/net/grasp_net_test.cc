#include <grasp/detect/net/grasp_net.h>

#include <gtest/gtest.h>

namespace grasp::net {
namespace {

int64_t Parameters(torch::nn::Module& m) {
  int64_t n = 0;
  for (const auto& p : m.parameters()) n += p.numel();
  return n;
}

TEST(GraspNet, OutputsForEveryHeadAnchorsAndRem) {
  torch::NoGradGuard ng;
  for (AngleHead head : {AngleHead::kReg, AngleHead::kCls, AngleHead::kRot})
    for (int anchors : {1, 7})
      for (bool rem : {false, true}) {
        GraspNetConfig cfg;
        cfg.width = 0.125;
        cfg.anchors = anchors;
        cfg.angle_head = head;
        cfg.rem = rem;
        GraspNet net(cfg);
        net->eval();
        const GraspNetOutput out = net->forward(torch::rand({2, 3, 160, 160}));
        EXPECT_EQ(out.final.sizes(), (std::vector<int64_t>{2, anchors, 5 + AngleOutputs(head), 5, 5}));
        EXPECT_EQ(out.intermediate.defined(), rem);
        if (rem) {
          EXPECT_EQ(out.intermediate.sizes(), (std::vector<int64_t>{2, anchors, 9, 5, 5}));
        }
      }
}

TEST(GraspNet, RemReplacesTheLastLayerAndItsActivationSwitchChangesTheOutput) {
  torch::manual_seed(1);
  GraspNetConfig plain;
  plain.width = 0.25;
  plain.rem = false;
  GraspNetConfig rem = plain;
  rem.rem = true;
  GraspNet a(plain), b(rem);
  // Same trunk size; the REM's parameters differ from the one 3 x 3 layer it replaces.
  EXPECT_NE(Parameters(*a), Parameters(*b));
  GraspNetConfig no_act = rem;
  no_act.rotation_activation = false;
  torch::manual_seed(2);
  GraspNet c(rem);
  torch::manual_seed(2);
  GraspNet d(no_act);
  // Training mode: batch statistics keep the untrained features at unit scale (with the initial running
  // statistics they shrink towards zero through the 17 layers).
  c->train();
  d->train();
  torch::NoGradGuard ng;
  const torch::Tensor x = torch::rand({2, 3, 96, 96});
  EXPECT_GT((c->forward(x).final - d->forward(x).final).abs().max().item<float>(), 1e-3);
  EXPECT_THROW(AngleHeadFromString("polar"), std::invalid_argument);
  GraspNetConfig bad = plain;
  bad.anchors = 3;
  EXPECT_THROW(GraspNet{bad}, std::invalid_argument);
}

}  // namespace
}  // namespace grasp::net
