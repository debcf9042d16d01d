// grasp frames: reads a folder of real RGB-D frames through their camera files and says what each holds.
#include <cstdio>
#include <iostream>

#include "apps/app_io.h"
#include "apps/app_util.h"
#include <grasp/core/frame_folder.h>
#include <grasp/pipeline/frame_inspection.h>
#include <grasp/pipeline/frame_inspection_io.h>

namespace grasp::app {

void AddFrames(CLI::App& app, std::vector<Command>& cmds) {
  struct Opt {
    std::string dir, camera;
    bool json = false;
  };
  auto o = std::make_shared<Opt>();
  CLI::App* sub = app.add_subcommand(
      "frames",
      "Read a folder of real RGB-D frames (depth *depth*.png/.npy/.tiff, colour, masks) through their camera "
      "files; print each frame's size, depth units, valid pixels and table plane");
  sub->add_option("--dir", o->dir, "Folder of frames (searched recursively)")->required();
  sub->add_option("--camera", o->camera,
                  "Camera file for every frame (default: intrinsics.json beside each frame or above it)");
  sub->add_flag("--json", o->json, "One JSON document on standard output instead of a table");
  cmds.push_back(
      {sub, [o] {
         const std::vector<FramePaths> paths =
             FindFrames(o->dir, o->camera.empty() ? std::nullopt : std::optional<std::filesystem::path>(o->camera));
         nlohmann::json all = nlohmann::json::array();
         for (const FramePaths& p : paths) {
           const pipeline::FrameInspection f = pipeline::InspectFrame(LoadFrame(p));
           all.push_back(pipeline::ToJson(f));
           if (o->json) continue;
           std::printf("%-28s %4dx%-4d %-46s valid %5.1f %%  %s", f.id.c_str(), f.width, f.height, f.depth.c_str(),
                       100 * f.valid_fraction, ToString(f.intrinsics).c_str());
           if (f.table)
             std::printf("  table %.3f m, rms %.1f mm, inliers %.0f %%", f.table_distance_m.value_or(NAN),
                         1000 * f.table->rms_m, 100 * f.table->inlier_fraction);
           else
             std::printf("  no table: %s", f.table_error.c_str());
           if (f.has_mask) std::printf("  mask: %d objects", f.mask_objects);
           std::printf("\n");
         }
         if (o->json)
           std::cout << nlohmann::json{{"format", "grasp-frames/1"}, {"dir", o->dir}, {"frames", all}}.dump(2) << "\n";
         else
           std::printf("%zu frames read from %s\n", paths.size(), o->dir.c_str());
         return 0;
       }});
}

}  // namespace grasp::app
