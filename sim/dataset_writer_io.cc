// The JSON files of a synthetic dataset (dataset_writer_io.h): scene.json and intrinsics.json.
#include <grasp/sim/dataset_writer_io.h>

#include <nlohmann/json.hpp>

#include <grasp/core/camera_io.h>
#include <grasp/core/gripper_io.h>
#include <grasp/core/io_util.h>
#include <grasp/sim/synth_io.h>

namespace grasp::sim {

void WriteSynthIndex(const std::filesystem::path& out_dir, const std::vector<SynthScene>& synth_scenes,
                     const SynthOptions& opt, uint64_t seed, int first_id) {
  nlohmann::json scenes = nlohmann::json::array();
  for (const SynthScene& s : synth_scenes) scenes.push_back(ToJson(s));
  const auto& g = opt.gripper;
  nlohmann::json root = {
      {"format", "grasp-synth/1"},
      {"depth_kind", "z"},
      {"depth_file", opt.depth_format == "png" ? "pcdXXXXd.png, 16-bit millimetres" : "pcdXXXXd.tiff, float32 metres"},
      {"depth_holes", "0"},
      {"frames", "table: z up, table surface z = 0; camera: OpenCV (x right, y down, z forward); metres"},
      {"intrinsics", ToJson(opt.intrinsics)},
      {"gripper", ToJson(g)},
      {"seed", seed},
      {"first_id", first_id},
      {"scenes", scenes}};
  WriteFileAtomic(out_dir / "intrinsics.json", ToJson(opt.intrinsics).dump(1) + "\n");
  WriteFileAtomic(out_dir / "scene.json", root.dump(1) + "\n");
}

}  // namespace grasp::sim
