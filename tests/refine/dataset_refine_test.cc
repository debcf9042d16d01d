// A refinement as a predictions grasp (dataset_refine.h) and its grasp3d record (detect/grasp_record_io.h): what the
// refiner writes reads back as the same typed record, a file without the optional fields still reads, and a
// malformed field is named by its JSON path.
#include <grasp/refine/dataset_refine.h>

#include <cmath>

#include <gtest/gtest.h>

#include <grasp/core/io_util.h>
#include <grasp/detect/grasp_record_io.h>
#include <grasp/detect/predictions.h>
#include <grasp/detect/predictions_io.h>
#include <grasp/refine/dataset_refine_io.h>

namespace grasp::refine {
namespace {

RefinedGrasp Sample() {
  RefinedGrasp g;
  g.rect = {100, 120, 0.3, 40, 20, 0};
  g.grasp3d.center_m = {0.01, -0.02, 0.45};
  g.grasp3d.contact1_m = {0.02, -0.02, 0.45};
  g.grasp3d.contact2_m = {0.0, -0.02, 0.45};
  g.grasp3d.closing_axis = {1, 0, 0};
  g.grasp3d.approach = {0, 0, 1};
  g.grasp3d.opening_mm = 20;
  g.grasp3d.approach_depth_mm = 12;
  g.grasp3d.grasp_height_mm = 15;
  g.quality = {3.5, 0.4, 2.0, true};
  g.report.feasible = true;
  g.report.refined = true;
  g.report.shares = {{"edge", 0.5}, {"prior", 0.1}};
  g.report.dominant = "edge";
  return g;
}

TEST(RefinedIo, RecordRoundTrips) {
  const Grasp3DRecord r = RecordOf(Sample(), true);
  const nlohmann::json j = ToJson(r);
  EXPECT_FALSE(j.contains("infeasible_reason"));  // only for an infeasible grasp
  EXPECT_EQ(j.at("contacts_m").size(), 2u);
  const Grasp3DRecord back = Grasp3DFromJson(j, "x");
  EXPECT_TRUE(back.feasible);
  EXPECT_TRUE(back.force_closure);
  EXPECT_TRUE(back.approximate);
  ASSERT_TRUE(back.pose && back.quality);
  EXPECT_EQ(back.pose->center_m, r.pose->center_m);
  EXPECT_EQ(back.pose->contact1_m, r.pose->contact1_m);
  EXPECT_EQ(back.pose->contact2_m, r.pose->contact2_m);
  EXPECT_EQ(back.pose->closing_axis, r.pose->closing_axis);
  EXPECT_EQ(back.pose->approach, r.pose->approach);
  EXPECT_EQ(back.pose->opening_mm, 20);
  EXPECT_EQ(back.pose->approach_depth_mm, 12);
  EXPECT_EQ(back.pose->grasp_height_mm, 15);
  EXPECT_EQ(back.quality->antipodal_angle_deg, 3.5);
  EXPECT_EQ(back.quality->clearance_mm, 2.0);
  EXPECT_EQ(ToJson(back), j);
}

TEST(RefinedIo, UnusableDepthHasNoPose) {
  const nlohmann::json j = ToJson(UnusableDepthRecord("no table plane"));
  EXPECT_EQ(
      j, nlohmann::json(
             {{"feasible", false}, {"force_closure", false}, {"infeasible_reason", "depth unusable: no table plane"}}));
  const Grasp3DRecord r = Grasp3DFromJson(j, "x");
  EXPECT_FALSE(r.pose);
  EXPECT_FALSE(r.feasible);
  EXPECT_EQ(r.infeasible_reason, "depth unusable: no table plane");
}

TEST(RefinedIo, AMinimalRecordReadsWithItsTableUnknown) {
  const nlohmann::json j = {{"center_m", {0, 0, 0.5}},
                            {"closing_axis", {1, 0, 0}},
                            {"approach", {0, 0, 1}},
                            {"opening_mm", 18},
                            {"feasible", true}};
  const Grasp3DRecord r = Grasp3DFromJson(j, "x");
  ASSERT_TRUE(r.pose);
  EXPECT_TRUE(std::isnan(r.pose->grasp_height_mm));
  EXPECT_FALSE(r.force_closure);
  EXPECT_FALSE(r.approximate);
  EXPECT_FALSE(r.quality);
}

TEST(RefinedIo, AMalformedFieldIsNamedByItsPath) {
  nlohmann::json j = ToJson(RecordOf(Sample(), false));
  j["center_m"] = "here";
  try {
    Grasp3DFromJson(j, JsonPlace("f.json", "/images/0/grasps/0/grasp3d"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "f.json: /images/0/grasps/0/grasp3d/center_m: must be [x, y, z], got a string");
  }
  j = ToJson(RecordOf(Sample(), false));
  j["opening_mm"] = nullptr;
  EXPECT_THROW(Grasp3DFromJson(j, "x"), InputError);
}

TEST(RefinedIo, StoreRefinementKeepsTheInputAndItsScore) {
  PredictedGrasp g;
  g.rect = {90, 110, 0.1, 50, 20, 0.75};
  g.candidate = true;
  const RefinedGrasp r = Sample();
  StoreRefinement(r, false, &g);
  EXPECT_EQ(g.rect.x, 100);
  EXPECT_EQ(g.rect.score, 0.75);
  ASSERT_TRUE(g.input && g.grasp3d && g.refine_report);
  EXPECT_EQ(g.input->x, 90);
  EXPECT_TRUE(*g.candidate);
  EXPECT_TRUE(g.grasp3d->force_closure);
  EXPECT_EQ(g.refine_report->dominant, "edge");
  // In the file: the refinement's keys beside the rectangle, and they read back as the same values.
  Predictions p;
  p.images.push_back({"a", {g}, ""});
  const nlohmann::json j = ToJson(p);
  const nlohmann::json& o = j.at("images").at(0).at("grasps").at(0);
  EXPECT_EQ(o.at("input").at("x"), 90);
  EXPECT_TRUE(o.at("candidate").get<bool>());
  EXPECT_EQ(o.at("refine_report").at("dominant"), "edge");
  EXPECT_EQ(o.at("refine_report").at("costs").at("edge"), 0.5);
  const Predictions back = PredictionsFromJson(j, "x");
  const PredictedGrasp& b = back.images.at(0).grasps.at(0);
  ASSERT_TRUE(b.input && b.grasp3d && b.refine_report && b.candidate);
  EXPECT_EQ(b.input->x, 90);
  EXPECT_EQ(b.input->score, 0.75);
  EXPECT_TRUE(b.grasp3d->force_closure);
  EXPECT_EQ(b.refine_report->shares.size(), 2u);
  EXPECT_TRUE(b.extra_json.empty()) << b.extra_json;
  EXPECT_EQ(ToJson(back), j);
}

TEST(DatasetRefine, RangeModelNamesItsParameter) {
  EXPECT_EQ(RangeModelFromString("table"), RangeModel::kTable);
  EXPECT_EQ(RangeModelFromString("nominal"), RangeModel::kNominal);
  EXPECT_EQ(ToString(RangeModel::kNominal), "nominal");
  try {
    RangeModelFromString("flat");
    FAIL();
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("range_model"), std::string::npos) << m;
    EXPECT_EQ(m.find("--"), std::string::npos) << m;
  }
}

TEST(DatasetRefine, WithoutIntrinsicsZDepthIsReadThroughTheNominalOnesAndFlagged) {
  Dataset ds;
  ds.root = "/nonexistent-dataset";
  ds.depth_kind = DepthKind::kZ;
  const DatasetIntrinsics d = ChooseDatasetIntrinsics(ds, "", RangeModel::kTable);
  EXPECT_TRUE(d.approximate);
  EXPECT_EQ(d.intrinsics.fx, Intrinsics::NominalKinect().fx);
  EXPECT_FALSE(d.note.empty());
  const nlohmann::json j = ToJson(d);
  EXPECT_EQ(j.at("source"), "nominal Kinect (approximate geometry)");
  EXPECT_FALSE(j.contains("images_fitted"));
}

}  // namespace
}  // namespace grasp::refine
