#include <grasp/detect/split.h>
#include <grasp/detect/split_io.h>

#include <map>
#include <set>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/test_util.h"

namespace grasp {
namespace {

using test::SharedData;
using test::TempDir;

// A dataset of `n` labelled samples with object ids cycling through `objects`.
Dataset FakeDataset(int n, int objects) {
  Dataset ds;
  for (int i = 0; i < n; ++i) {
    Sample s;
    char id[16];
    std::snprintf(id, sizeof id, "pcd%04d", i);
    s.id = id;
    s.object_id = objects > 0 ? (i * 7) % objects : -1;
    s.positives.push_back(MakeLabelled(GraspRect{10, 10, 0, 20, 10}));
    ds.samples.push_back(s);
  }
  return ds;
}

void ExpectPartition(const Split& s, size_t n) {
  std::set<std::string> tests;
  for (const Fold& f : s.folds) {
    EXPECT_EQ(f.test.size() + f.train.size() + f.val.size(), n);
    std::set<std::string> all(f.test.begin(), f.test.end());
    all.insert(f.train.begin(), f.train.end());
    all.insert(f.val.begin(), f.val.end());
    EXPECT_EQ(all.size(), n);  // disjoint
    for (const auto& id : f.test) EXPECT_TRUE(tests.insert(id).second) << id << " tested twice";
  }
  EXPECT_EQ(tests.size(), n);
}

TEST(Split, ImageWisePartitionsAndCarvesValidation) {
  const Dataset ds = FakeDataset(80, 0);
  SplitOptions opt;
  const Split s = MakeSplit(ds, opt);
  ASSERT_EQ(s.folds.size(), 5u);
  ExpectPartition(s, 80);
  for (const Fold& f : s.folds) {
    EXPECT_EQ(f.test.size(), 16u);
    EXPECT_EQ(f.val.size(), 13u);  // round(0.2 * 64)
    EXPECT_EQ(f.train.size(), 51u);
  }
}

TEST(Split, SeededAndRepeatable) {
  const Dataset ds = FakeDataset(40, 0);
  SplitOptions a;
  const Split s1 = MakeSplit(ds, a), s2 = MakeSplit(ds, a);
  EXPECT_EQ(ToJson(s1), ToJson(s2));
  a.seed = 1;
  EXPECT_NE(ToJson(MakeSplit(ds, a))["folds"], ToJson(s1)["folds"]);
  // The permutation is pinned (not std::shuffle, which differs between standard libraries).
  const auto p = SeededPermutation(6, 0);
  std::vector<size_t> sorted(p.begin(), p.end());
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(sorted, (std::vector<size_t>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(SeededPermutation(6, 0), p);
}

TEST(Split, ObjectWiseOnRealCornellKeepsObjectsApart) {
  REQUIRE_SHARED_DATA("cornell/01");
  const Dataset ds = LoadCornell(SharedData() / "cornell/01");
  std::map<std::string, int> object_of;
  for (const Sample& s : ds.samples) object_of[s.id] = s.object_id;
  for (uint64_t seed : {0ULL, 1ULL, 7ULL}) {
    SplitOptions opt;
    opt.kind = SplitKind::kObject;
    opt.seed = seed;
    const Split s = MakeSplit(ds, opt);
    ExpectPartition(s, ds.samples.size());
    for (const Fold& f : s.folds) {
      std::set<int> test_objects, train_objects, val_objects;
      for (const auto& id : f.test) test_objects.insert(object_of.at(id));
      for (const auto& id : f.train) train_objects.insert(object_of.at(id));
      for (const auto& id : f.val) val_objects.insert(object_of.at(id));
      for (int o : test_objects) {
        EXPECT_FALSE(train_objects.count(o)) << "object " << o << " in test and train of fold " << f.index;
        EXPECT_FALSE(val_objects.count(o)) << "object " << o << " in test and val of fold " << f.index;
      }
      for (int o : val_objects) EXPECT_FALSE(train_objects.count(o)) << "object " << o << " in val and train";
      EXPECT_FALSE(f.val.empty());
      // 21 objects over 5 folds: each test part has 4-5 objects and about 16 images.
      EXPECT_GE(test_objects.size(), 4u);
      EXPECT_GE(f.test.size(), 14u);
      EXPECT_LE(f.test.size(), 18u);
    }
  }
}

TEST(Split, JsonRoundTripAndValidation) {
  TempDir t;
  const Dataset ds = FakeDataset(30, 10);
  SplitOptions opt;
  opt.kind = SplitKind::kObject;
  opt.seed = 3;
  const Split s = MakeSplit(ds, opt);
  SaveSplit(t / "s.json", s);
  const Split back = LoadSplit(t / "s.json");
  EXPECT_EQ(ToJson(back), ToJson(s));
  EXPECT_NO_THROW(ValidateSplit(back, "s.json", &ds));

  // A hand-edited file that swaps two images of different objects between folds keeps every structural rule but
  // puts each of the two objects in both a test and a training part: refused, naming the object.
  const std::string a = s.folds[0].test[0], b = s.folds[1].test[0];
  std::string text = ToJson(s).dump();
  auto replace_all = [&text](const std::string& from, const std::string& to) {
    for (size_t p = text.find(from); p != std::string::npos; p = text.find(from, p + to.size()))
      text.replace(p, from.size(), to);
  };
  replace_all("\"" + a + "\"", "\"@@\"");
  replace_all("\"" + b + "\"", "\"" + a + "\"");
  replace_all("\"@@\"", "\"" + b + "\"");
  const nlohmann::json j = nlohmann::json::parse(text);
  Split bad = SplitFromJson(j, "edited.json");  // structurally fine...
  try {
    ValidateSplit(bad, "edited.json", &ds);  // ...but it mixes an object across train and test
    ADD_FAILURE() << "accepted a split mixing objects";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("object"), std::string::npos) << e.what();
  }
  // A split for another dataset is refused.
  EXPECT_THROW(ValidateSplit(s, "s.json", &static_cast<const Dataset&>(FakeDataset(31, 10))), InputError);
  // Malformed JSON names the file.
  WriteFileAtomic(t / "broken.json", "{\"schema\": \"grasp-split/1\", \"kind\": \"image\"");
  try {
    LoadSplit(t / "broken.json");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("broken.json"), std::string::npos);
  }
}

TEST(Split, RefusesWhatCannotBeSplit) {
  SplitOptions opt;
  opt.kind = SplitKind::kObject;
  EXPECT_THROW(MakeSplit(FakeDataset(20, 4), opt), InputError);  // 4 objects, 5 folds
  EXPECT_THROW(MakeSplit(FakeDataset(20, 0), opt), InputError);  // no object ids
  opt.kind = SplitKind::kImage;
  opt.k = 1;
  EXPECT_THROW(MakeSplit(FakeDataset(20, 0), opt), InputError);
  opt.k = 5;
  opt.val_fraction = 1.0;
  EXPECT_THROW(MakeSplit(FakeDataset(20, 0), opt), InputError);
}

TEST(Split, WritesFormatAndReadsTheOldSchemaKey) {
  const Split s = MakeSplit(FakeDataset(30, 10), SplitOptions{});
  nlohmann::json j = ToJson(s);
  EXPECT_EQ(j.at("format"), "grasp-split/1");
  j.erase("format");
  EXPECT_THROW(SplitFromJson(j, "s.json"), InputError);  // splits were always tagged
  j["schema"] = "grasp-split/1";
  EXPECT_EQ(ToJson(SplitFromJson(j, "s.json")), ToJson(s));
}

}  // namespace
}  // namespace grasp
