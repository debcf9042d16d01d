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
  cmds.push_back({sub, [o] {
                    const std::vector<FramePaths> paths = FindFrames(
                        o->dir, o->camera.empty() ? std::nullopt : std::optional<std::filesystem::path>(o->camera));
                    std::vector<pipeline::FrameInspection> frames;
                    for (const FramePaths& p : paths) {
                      frames.push_back(pipeline::InspectFrame(LoadFrame(p)));
                      if (!o->json) std::printf("%s\n", pipeline::FormatFrameRow(frames.back()).c_str());
                    }
                    if (o->json)
                      std::cout << pipeline::ToJson(o->dir, frames).dump(2) << "\n";
                    else
                      std::printf("%zu frames read from %s\n", paths.size(), o->dir.c_str());
                    return 0;
                  }});
}

}  // namespace grasp::app
