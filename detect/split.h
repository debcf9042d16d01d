// k-fold cross-validation splits, image-wise or object-wise, each fold's training part with a validation part
// carved from it for model selection. Saved as JSON (split_io.h) so a study can be repeated exactly and one fold can
// run alone.
//
// Schema ("grasp-split/1"):
//   {"format": "grasp-split/1" ("schema" in older files, also read), "kind": "image" | "object", "k": 5, "seed": 0, "val_fraction": 0.2,
//    "folds": [{"fold": 0, "test": ["pcd0100", ...], "train": [...], "val": [...]}, ...]}
// For every fold, test, train and val are disjoint and together hold every sample; the test parts of the k folds
// partition the samples. Object-wise: no object id appears in two of {test, train, val} of one fold, and each
// object is in exactly one test part. Ids are sorted within each list.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <grasp/core/json_io.h>  // JsonPlace
#include <grasp/detect/dataset.h>

namespace grasp {

enum class SplitKind { kImage, kObject };
std::string ToString(SplitKind k);
SplitKind SplitKindFromString(const std::string& s);  // "image" or "object"; throws InputError otherwise

struct Fold {
  int index = 0;
  std::vector<std::string> test, train, val;
};

struct Split {
  SplitKind kind = SplitKind::kImage;
  int k = 5;
  uint64_t seed = 0;
  double val_fraction = 0.2;
  std::vector<Fold> folds;
};

struct SplitOptions {
  SplitKind kind = SplitKind::kImage;
  int k = 5;
  uint64_t seed = 0;
  double val_fraction = 0.2;  // of each training part, held out for model selection
  void Check() const;
};

// Builds a split over the dataset's complete samples. Object-wise needs every sample's object id and at least k
// objects (at least k + 1 when val_fraction > 0); otherwise throws InputError saying which.
Split MakeSplit(const Dataset& ds, const SplitOptions& opt);

// Checks the invariants in the header comment; throws InputError naming `where`, the pointer of the offending
// part ("split.json: /folds/2/test/4: pcd0100 is in the test part of two folds") and the id.
// With a dataset, also checks that the split covers exactly its samples and (object-wise) the object separation.
void ValidateSplit(const Split& s, const JsonPlace& where, const Dataset* ds = nullptr);

// The permutation of 0..n-1 used by the splits: Fisher-Yates driven by std::mt19937_64 with an explicit unbiased
// bounded draw, so it is the same on every standard library (std::shuffle is not).
std::vector<size_t> SeededPermutation(size_t n, uint64_t seed);

// A line per fold, each ending in a newline: "fold I: test N, train N, val N".
std::string FormatFoldSizes(const Split& s);

}  // namespace grasp
