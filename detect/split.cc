#include <grasp/detect/split.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <set>

#include <grasp/core/io_util.h>
#include <grasp/core/json_io.h>

namespace grasp {

std::string ToString(SplitKind k) { return k == SplitKind::kImage ? "image" : "object"; }

SplitKind SplitKindFromString(const std::string& s) {
  if (s == "image") return SplitKind::kImage;
  if (s == "object") return SplitKind::kObject;
  throw InputError("split kind \"" + s + "\" is not \"image\" or \"object\"");
}

void SplitOptions::Check() const {
  if (k < 2) throw InputError("split k (folds) must be at least 2 (got " + std::to_string(k) + ")");
  if (!(val_fraction >= 0 && val_fraction < 1))
    throw InputError("split val_fraction must be in [0, 1) (got " + std::to_string(val_fraction) + ")");
}

std::vector<size_t> SeededPermutation(size_t n, uint64_t seed) {
  std::vector<size_t> p(n);
  for (size_t i = 0; i < n; ++i) p[i] = i;
  std::mt19937_64 rng(seed);
  for (size_t i = n; i > 1; --i) {
    // Unbiased draw in [0, i): rejection of the top partial range.
    const uint64_t bound = i;
    const uint64_t limit = std::numeric_limits<uint64_t>::max() - std::numeric_limits<uint64_t>::max() % bound;
    uint64_t r;
    do r = rng();
    while (r >= limit);
    std::swap(p[i - 1], p[r % bound]);
  }
  return p;
}

namespace {

// Carves a validation part of about `fraction` of `train` out of it. Groups are kept whole (images for image-wise,
// objects for object-wise): `groups` maps each group to its ids.
void CarveValidation(const std::vector<std::vector<std::string>>& groups, double fraction, uint64_t seed, Fold* fold) {
  size_t total = 0;
  for (const auto& g : groups) total += g.size();
  const size_t want = static_cast<size_t>(std::llround(fraction * static_cast<double>(total)));
  const auto perm = SeededPermutation(groups.size(), seed);
  size_t taken = 0;
  std::vector<bool> in_val(groups.size(), false);
  for (size_t idx : perm) {
    if (taken >= want) break;
    // Keep at least one group for training.
    if (taken + groups[idx].size() >= total) continue;
    in_val[idx] = true;
    taken += groups[idx].size();
  }
  for (size_t i = 0; i < groups.size(); ++i)
    for (const auto& id : groups[i]) (in_val[i] ? fold->val : fold->train).push_back(id);
}

}  // namespace

Split MakeSplit(const Dataset& ds, const SplitOptions& opt) {
  opt.Check();
  Split s;
  s.kind = opt.kind;
  s.k = opt.k;
  s.seed = opt.seed;
  s.val_fraction = opt.val_fraction;

  // Groups: one per image, or one per object.
  std::vector<std::vector<std::string>> groups;
  if (opt.kind == SplitKind::kImage) {
    for (const Sample& smp : ds.samples) groups.push_back({smp.id});
  } else {
    std::map<int, std::vector<std::string>> by_object;
    for (const Sample& smp : ds.samples) {
      if (smp.object_id < 0)
        throw InputError("object-wise split: sample " + smp.id +
                         " has no object id (is z.txt beside the dataset or given with --object-ids?)");
      by_object[smp.object_id].push_back(smp.id);
    }
    for (auto& [obj, ids] : by_object) groups.push_back(ids);
  }
  const size_t need = static_cast<size_t>(opt.k) + (opt.val_fraction > 0 ? 1 : 0);
  if (groups.size() < need)
    throw InputError(std::string("cannot make ") + std::to_string(opt.k) + " " + ToString(opt.kind) +
                     "-wise folds from " + std::to_string(groups.size()) + " " +
                     (opt.kind == SplitKind::kImage ? "images" : "objects") + " (need at least " +
                     std::to_string(need) + ")");

  // Assign groups to test folds: shuffled, then largest first (stable), each to the fold with the fewest images.
  const auto perm = SeededPermutation(groups.size(), opt.seed);
  std::vector<size_t> order(perm.begin(), perm.end());
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return groups[a].size() > groups[b].size(); });
  std::vector<size_t> load(opt.k, 0);
  std::vector<int> fold_of(groups.size(), 0);
  for (size_t g : order) {
    const int f = static_cast<int>(std::min_element(load.begin(), load.end()) - load.begin());
    fold_of[g] = f;
    load[f] += groups[g].size();
  }
  for (int f = 0; f < opt.k; ++f) {
    Fold fold;
    fold.index = f;
    std::vector<std::vector<std::string>> rest;
    for (size_t g = 0; g < groups.size(); ++g) {
      if (fold_of[g] == f)
        fold.test.insert(fold.test.end(), groups[g].begin(), groups[g].end());
      else
        rest.push_back(groups[g]);
    }
    CarveValidation(rest, opt.val_fraction, opt.seed * 1000003ULL + 17 + static_cast<uint64_t>(f), &fold);
    std::sort(fold.test.begin(), fold.test.end());
    std::sort(fold.train.begin(), fold.train.end());
    std::sort(fold.val.begin(), fold.val.end());
    s.folds.push_back(std::move(fold));
  }
  ValidateSplit(s, "generated split", &ds);
  return s;
}

void ValidateSplit(const Split& s, const JsonPlace& where, const Dataset* ds) {
  const JsonPlace folds = where.Key("folds");
  if (s.k != static_cast<int>(s.folds.size()))
    where.Key("k").Fail("is " + std::to_string(s.k) + " but " + std::to_string(s.folds.size()) + " folds are listed");
  std::set<std::string> all_tests;
  std::set<std::string> universe;
  for (size_t f = 0; f < s.folds.size(); ++f) {
    const Fold& fold = s.folds[f];
    const JsonPlace at = folds.Index(f);
    if (fold.index != static_cast<int>(f))
      at.Key("fold").Fail("folds must be listed in order 0..k-1 (found fold " + std::to_string(fold.index) +
                          " at position " + std::to_string(f) + ")");
    std::set<std::string> seen;
    for (const auto& [part, name] : {std::pair{&fold.test, "test"}, {&fold.train, "train"}, {&fold.val, "val"}})
      for (size_t i = 0; i < part->size(); ++i)
        if (!seen.insert((*part)[i]).second) at.Key(name).Index(i).Fail((*part)[i] + " appears twice in the fold");
    if (fold.test.empty()) at.Key("test").Fail("the test part is empty");
    if (fold.train.empty()) at.Key("train").Fail("the training part is empty");
    for (size_t i = 0; i < fold.test.size(); ++i)
      if (!all_tests.insert(fold.test[i]).second)
        at.Key("test").Index(i).Fail(fold.test[i] + " is in the test part of two folds");
    if (f == 0)
      universe = seen;
    else if (seen != universe)
      at.Fail("fold " + std::to_string(f) + " does not cover the same samples as fold 0");
  }
  if (all_tests != universe) folds.Fail("the test parts do not cover every sample");
  if (!ds) return;
  std::set<std::string> ds_ids;
  std::map<std::string, int> object_of;
  for (const Sample& smp : ds->samples) {
    ds_ids.insert(smp.id);
    object_of[smp.id] = smp.object_id;
  }
  for (const auto& id : universe)
    if (!ds_ids.count(id)) folds.Fail("sample " + id + " is not in the dataset " + ds->root.string());
  for (const auto& id : ds_ids)
    if (!universe.count(id))
      folds.Fail("dataset sample " + id + " is in no fold (was the split made for another dataset?)");
  if (s.kind != SplitKind::kObject) return;
  for (size_t f = 0; f < s.folds.size(); ++f) {
    const Fold& fold = s.folds[f];
    std::map<int, std::string> part_of_object;
    const std::pair<const std::vector<std::string>*, const char*> parts[] = {
        {&fold.test, "test"}, {&fold.train, "train"}, {&fold.val, "val"}};
    for (const auto& [ids, name] : parts)
      for (const auto& id : *ids) {
        const int obj = object_of[id];
        auto [it, ins] = part_of_object.emplace(obj, name);
        if (!ins && it->second != name)
          folds.Index(f).Fail("object " + std::to_string(obj) + " is in both " + it->second + " and " + name +
                              " (sample " + id + ")");
      }
  }
}

std::string FormatFoldSizes(const Split& s) {
  std::string text;
  for (const Fold& f : s.folds)
    text += "fold " + std::to_string(f.index) + ": test " + std::to_string(f.test.size()) + ", train " +
            std::to_string(f.train.size()) + ", val " + std::to_string(f.val.size()) + "\n";
  return text;
}

}  // namespace grasp
