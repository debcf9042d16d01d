// The synthetic dataset on disk: Cornell's layout plus scene.json, intrinsics.json (dataset_writer_io.cc) and z.txt.
#include <grasp/sim/synth.h>

#include <cstdio>
#include <sstream>
#include <vector>

#include <grasp/core/image_io.h>
#include <grasp/core/io_util.h>
#include <grasp/detect/dataset.h>
#include <grasp/sim/dataset_writer_io.h>

namespace grasp::sim {

SynthSample MakeSynthSample(int index, uint64_t seed, const SynthOptions& opt, int first_id) {
  char id[16];
  std::snprintf(id, sizeof id, "pcd%04d", first_id + index);
  const uint64_t scene_seed = seed * 0x100000001b3ULL + 0x51ed270b27ULL * static_cast<uint64_t>(index + 1);
  // Object ids: unique per scene so object-wise splits never share a synthetic object between folds.
  const int first_object = 100000 + (first_id + index) * 10;
  SynthSample out;
  out.scene = GenerateScene(id, scene_seed, first_object, opt);
  out.rendered = RenderScene(out.scene, opt);
  std::mt19937_64 rng(scene_seed + 7);
  out.positives = PositiveRects(out.scene, opt, &rng);
  out.negatives = NegativeRects(out.scene, opt, &rng);
  return out;
}

SynthSummary WriteSynthDataset(const std::filesystem::path& out_dir, int count, uint64_t seed, const SynthOptions& opt,
                               int first_id) {
  opt.Check();
  if (count < 1) throw InputError("synth: count must be at least 1");
  if (first_id < 1035 || first_id + count - 1 > 9999)
    throw InputError("synth: ids must lie in 1035..9999 (Cornell uses 0000..1034); got " + std::to_string(first_id) +
                     ".." + std::to_string(first_id + count - 1));
  SynthSummary sum;
  std::vector<SynthScene> scenes;
  std::ostringstream ztxt;
  for (int i = 0; i < count; ++i) {
    SynthSample sample = MakeSynthSample(i, seed, opt, first_id);
    const SynthScene& s = sample.scene;
    const RenderedScene& r = sample.rendered;
    const auto& pos = sample.positives;
    const auto& neg = sample.negatives;
    const std::string& id = s.id;
    WriteImageAtomic(out_dir / (std::string(id) + "r.png"), r.bgr);
    WriteDepth(out_dir / (std::string(id) + "d." + opt.depth_format), r.depth_m);
    WriteCornellRectFile(out_dir / (std::string(id) + "cpos.txt"), pos);
    WriteCornellRectFile(out_dir / (std::string(id) + "cneg.txt"), neg);
    // One z.txt line per rectangle, as in Cornell; the image's object is its first graspable one.
    int main_object = s.objects.front().object_id;
    std::string desc = s.objects.front().kind;
    for (const auto& o : s.objects)
      if (o.graspable()) {
        main_object = o.object_id;
        desc = o.kind;
        break;
      }
    for (size_t k = 0; k < pos.size() + neg.size(); ++k)
      ztxt << (first_id + i) << " " << main_object << " synthetic_" << desc << " none\n";
    scenes.push_back(s);
    ++sum.scenes;
    sum.objects += static_cast<int>(s.objects.size());
    for (const auto& o : s.objects) sum.graspable_objects += o.graspable();
    sum.positives += static_cast<int>(pos.size());
    sum.negatives += static_cast<int>(neg.size());
  }
  WriteFileAtomic(out_dir / "z.txt", ztxt.str());
  WriteSynthIndex(out_dir, scenes, opt, seed, first_id);
  return sum;
}

std::string SynthSummary::Describe() const {
  return std::to_string(objects) + " objects (" + std::to_string(graspable_objects) + " graspable), " +
         std::to_string(positives) + " positive and " + std::to_string(negatives) + " negative rectangles";
}

}  // namespace grasp::sim
