#include "harnesses.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <stdexcept>

#include <grasp/arm/dobot_protocol.h>
#include <grasp/calibrate/calibrate_recording.h>
#include <grasp/calibrate/calibration_io.h>
#include <grasp/calibrate/importers.h>
#include <grasp/calibrate/recording.h>
#include <grasp/calibrate/recording_io.h>
#include <grasp/core/camera.h>
#include <grasp/core/camera_file.h>
#include <grasp/core/camera_file_io.h>
#include <grasp/core/camera_io.h>
#include <grasp/core/gripper.h>
#include <grasp/core/gripper_io.h>
#include <grasp/core/image_io.h>
#include <grasp/core/io_util.h>
#include <grasp/core/json_io.h>
#include <grasp/core/mat_file.h>
#include <grasp/core/npy.h>
#include <grasp/detect/dataset.h>
#include <grasp/detect/eval.h>
#include <grasp/detect/eval_io.h>
#include <grasp/detect/predictions.h>
#include <grasp/detect/predictions_io.h>
#include <grasp/detect/split.h>
#include <grasp/detect/split_io.h>
#include <grasp/pipeline/plan.h>
#include <grasp/pipeline/targets.h>
#include <grasp/pipeline/targets_io.h>
#ifdef GRASP_FUZZ_WITH_TORCH
#include <grasp/detect/net/detector.h>
#include <grasp/detect/net/trainer.h>
#include <grasp/detect/net/trainer_io.h>
#endif

namespace grasp::fuzz {

namespace {

namespace fs = std::filesystem;

std::string Text(const uint8_t* data, size_t size) { return std::string(reinterpret_cast<const char*>(data), size); }

// A broken invariant: reported like a crash (libFuzzer saves the input).
[[noreturn]] void Finding(const std::string& what) {
  std::fprintf(stderr, "fuzz finding: %s\n", what.c_str());
  std::abort();
}

// A folder of this process for the readers that take a path: /dev/shm (memory) where it exists.
const fs::path& ScratchDir() {
  static const fs::path dir = [] {
    const fs::path base = fs::is_directory("/dev/shm") ? fs::path("/dev/shm") : fs::temp_directory_path();
    fs::path d = base / ("grasp-fuzz-" + std::to_string(::getpid()));
    fs::create_directories(d);
    // Removed when the run ends (libFuzzer exits through exit(): -runs, -max_total_time, a finding's abort aside),
    // so that runs do not pile folders up in /dev/shm, which is memory.
    std::atexit([] {
      std::error_code ec;
      fs::remove_all(fs::path(fs::is_directory("/dev/shm") ? "/dev/shm" : fs::temp_directory_path()) /
                         ("grasp-fuzz-" + std::to_string(::getpid())),
                     ec);
    });
    return d;
  }();
  return dir;
}

// The input as the file `name` of the scratch folder (rewritten for every input).
fs::path AsFile(const uint8_t* data, size_t size, const std::string& name) {
  const fs::path p = ScratchDir() / name;
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  if (!out) Finding("cannot write the scratch file " + p.string());
  return p;
}

// Runs `f`, letting through the project's input error only.
template <typename F>
void Reading(F&& f) {
  try {
    f();
  } catch (const InputError&) {}
}

// The JSON readers: ReadJsonFile is ReadTextFile + ParseJsonText, the Load* functions XFromJson(ReadJsonFile(path)).
nlohmann::json Json(const uint8_t* data, size_t size, const std::string& name) {
  return ParseJsonText(Text(data, size), name);
}

// ---- detect: datasets' labels

void CornellRect(const uint8_t* d, size_t n) {
  Reading([&] { CornellRectsFromText(Text(d, n), "pcd0100cpos.txt"); });
}
void CornellObjectIds(const uint8_t* d, size_t n) {
  Reading([&] {
    std::vector<Warning> w;
    CornellObjectIdsFromText(Text(d, n), "z.txt", &w);
  });
}
// The parse with all its checks on every input, and the whole reader (which also fills a 640 x 480 image: 1.2 MB,
// about 4 ms per input under ASan, twenty times the parse) on one input in 16, chosen by a hash of its bytes so that
// a replayed input takes the same path. The fill relies on one thing the parse checks: every index a pixel.
void CornellPointCloud(const uint8_t* d, size_t n) {
  Reading([&] {
    for (const CloudPoint& p : CornellPointCloudPointsFromText(Text(d, n), "pcd0100.txt"))
      if (p.index < 0 || p.index >= 640L * 480) Finding("point index " + std::to_string(p.index) + " is not a pixel");
  });
  uint32_t h = 2166136261u;  // FNV-1a
  for (size_t i = 0; i < n; ++i) h = (h ^ d[i]) * 16777619u;
  if (h % 16 == 0) Reading([&] { CornellPointCloudFromText(Text(d, n), "pcd0100.txt"); });
}
void SupplementAnnotation(const uint8_t* d, size_t n) {
  Reading([&] { SupplementAnnotationsFromText(Text(d, n), "pcd0210r_preprocessed_1.txt"); });
}
void JacquardGrasp(const uint8_t* d, size_t n) {
  Reading([&] { JacquardGraspsFromText(Text(d, n), "0_a_grasps.txt"); });
}

// ---- detect, refine, pipeline: JSON files of the stages

void PredictionsFile(const uint8_t* d, size_t n) {
  Reading([&] { PredictionsFromJson(Json(d, n, "pred.json"), "pred.json"); });
}
void SplitFile(const uint8_t* d, size_t n) {
  Reading([&] { SplitFromJson(Json(d, n, "split.json"), "split.json"); });
}
void EvalReportFile(const uint8_t* d, size_t n) {
  Reading([&] { EvalReportFromJson(Json(d, n, "eval.json"), "eval.json"); });
}

// `grasp plan`'s reading of a refined-grasps file: the predictions, every grasp3d record, the ranking and the
// planning loop through a fixed eye-to-hand calibration (the shipped one).
const calibrate::HandEyeCalibration& ShippedCalibration() {
  static const calibrate::HandEyeCalibration cal = calibrate::LoadCalibration(GRASP_FUZZ_CALIBRATION);
  return cal;
}
void RefinedGrasps(const uint8_t* d, size_t n) {
  const calibrate::HandEyeCalibration& cal = ShippedCalibration();
  Reading([&] {
    Predictions p = PredictionsFromJson(Json(d, n, "refined.json"), "refined.json");
    pipeline::RankForceClosureFirst(&p);
    pipeline::PlanTargets(p, cal, pipeline::PlanOptionsFor(cal), true, "refined.json");
  });
}
void TargetsFile(const uint8_t* d, size_t n) {
  Reading([&] { pipeline::TargetsFromJson(Json(d, n, "targets.json"), "targets.json"); });
}

// ---- core: camera, gripper

void IntrinsicsFile(const uint8_t* d, size_t n) {
  Reading([&] { IntrinsicsFromJson(Json(d, n, "intrinsics.json"), "intrinsics.json"); });
}
void CameraFileFile(const uint8_t* d, size_t n) {
  Reading([&] { CameraFileFromJson(Json(d, n, "camera.json"), "camera.json"); });
}
void GripperFile(const uint8_t* d, size_t n) {
  Reading([&] { GripperFromJson(Json(d, n, "gripper.json"), "gripper.json"); });
}

// ---- calibrate: recordings, calibrations, importers

void RecordingFile(const uint8_t* d, size_t n) {
  Reading([&] { calibrate::RecordingFromJson(Json(d, n, "rec.json"), "rec.json", ScratchDir()); });
}
// `grasp calibrate`'s own call: the recording file, then the marker detected in the images it names that have no
// stored corners.
void RecordingWithCorners(const uint8_t* d, size_t n) {
  const fs::path p = AsFile(d, n, "rec.json");
  Reading([&] {
    std::vector<std::string> not_found;
    calibrate::LoadRecordingWithCorners(p, &not_found);
  });
}
void CalibrationFile(const uint8_t* d, size_t n) {
  Reading([&] { calibrate::CalibrationFromJson(Json(d, n, "cal.json"), "cal.json"); });
}
void RosCameraInfo(const uint8_t* d, size_t n) {
  Reading([&] { calibrate::RosCameraInfoFromText(Text(d, n), "camera_info.yaml"); });
}
void OpenCvCamera(const uint8_t* d, size_t n) {
  Reading([&] { calibrate::OpenCvCameraFromText(Text(d, n), "camera.yml"); });
}
void VispCamera(const uint8_t* d, size_t n) {
  Reading([&] { calibrate::VispCameraFromText(Text(d, n), "camera.xml"); });
}
void VispPose(const uint8_t* d, size_t n) {
  Reading([&] { calibrate::VispPoseFromText(Text(d, n), "franka_pose_rPe_1.yaml"); });
}
void KoidePose(const uint8_t* d, size_t n) {
  Reading([&] { calibrate::MatrixFromText(Text(d, n), "000_pose.csv"); });
}
void Open3dvParams(const uint8_t* d, size_t n) {
  Reading([&] { calibrate::Open3dvParamsFromText(Text(d, n), "param.txt", 1280, 1024); });
}
void Open3dvPose(const uint8_t* d, size_t n) {
  Reading([&] { calibrate::Open3dvPoseFromText(Text(d, n), "pos0.txt"); });
}

// ---- core: depth images and arrays. Both readers the command uses: ReadDepth (--intrinsics) and ReadDepthFrame
// (--camera; without a camera file here: default scales, no size check).

void Depth(const uint8_t* d, size_t n, const char* name) {
  const fs::path p = AsFile(d, n, name);
  Reading([&] { ReadDepth(p); });
  Reading([&] { ReadDepthFrame(p, nullptr); });
}
void DepthPng(const uint8_t* d, size_t n) { Depth(d, n, "depth.png"); }
void DepthTiff(const uint8_t* d, size_t n) { Depth(d, n, "depth.tiff"); }
void DepthNpy(const uint8_t* d, size_t n) { Depth(d, n, "depth.npy"); }
void MatFileBytes(const uint8_t* d, size_t n) {
  Reading([&] {
    const MatFile m = MatFileFromBytes(Text(d, n), "meta.mat");
    // What `grasp bench real` takes from it: every element of the 3 x 4 x n poses (At checks its indices against
    // the dimensions; an out_of_range here would be a reader that let dimensions and values disagree).
    if (const auto it = m.arrays.find("poses"); it != m.arrays.end() && it->second.dims.size() == 3)
      for (int k = 0; k < it->second.dims[2]; ++k)
        for (int i = 0; i < std::min(3, it->second.dims[0]); ++i)
          for (int j = 0; j < std::min(4, it->second.dims[1]); ++j) (void)it->second.At(i, j, k);
  });
}

// ---- arm: the serial protocol (bytes from the arm's link). DecodeOne throws std::invalid_argument, as its header
// documents; the streaming decoder never throws. A packet DecodeOne returns must be exactly the bytes it was given.

void DobotDecode(const uint8_t* d, size_t n) {
  const arm::Bytes b(d, d + n);
  try {
    const arm::Packet p = arm::DecodeOne(b);
    if (b.size() != p.params.size() + 6 || b[3] != p.id ||
        !std::equal(p.params.begin(), p.params.end(), b.begin() + 5) ||
        arm::Checksum(arm::Bytes(b.begin() + 3, b.end() - 1)) != b.back())
      Finding("DecodeOne returned a packet that is not the bytes it was given: " + arm::Hex(b));
    for (auto parse :
         {+[](const arm::Packet& q) { arm::ParsePose(q); }, +[](const arm::Packet& q) { arm::ParseAlarms(q); },
          +[](const arm::Packet& q) { arm::ParsePtpCmd(q); },
          +[](const arm::Packet& q) { arm::ParsePtpJointParams(q); },
          +[](const arm::Packet& q) { arm::ParsePtpCommonParams(q); },
          +[](const arm::Packet& q) { arm::ParseEndEffector(q); }}) {
      try {
        parse(p);
      } catch (const std::invalid_argument&) {}
    }
  } catch (const std::invalid_argument&) {}
  // The same bytes streamed whole and split in two: the same packets.
  arm::Decoder whole, split;
  const arm::Decoder::Result a = whole.Feed(b);
  const size_t half = n / 2;
  arm::Decoder::Result b1 = split.Feed(d, half);
  const arm::Decoder::Result b2 = split.Feed(d + half, n - half);
  b1.packets.insert(b1.packets.end(), b2.packets.begin(), b2.packets.end());
  if (!(a.packets == b1.packets)) Finding("the decoder's packets depend on how the bytes were split: " + arm::Hex(b));
}

#ifdef GRASP_FUZZ_WITH_TORCH
// ---- detect_net: training configs and model files (libtorch archives)

void TrainConfigFile(const uint8_t* d, size_t n) {
  Reading([&] { net::TrainConfigFromJson(Json(d, n, "train_config.json"), "train_config.json"); });
}
void ModelFile(const uint8_t* d, size_t n) {
  const fs::path p = AsFile(d, n, "model.pt");
  Reading([&] { net::Detector::Load(p); });
}
#endif

}  // namespace

const std::vector<FuzzTarget>& Targets() {
  static const std::vector<FuzzTarget> targets = {
      {"cornell_rect",
       "ReadCornellRectFile",
       CornellRect,
       {"shared/cornell/01/pcd*cpos.txt", "shared/cornell/01/pcd*cneg.txt", "shared/cornell/extra/*.txt",
        "data/scenes/pcd*c*.txt"}},
      {"cornell_object_ids",
       "ReadCornellObjectIds",
       CornellObjectIds,
       {"shared/cornell/z.txt", "data/scenes/z.txt"},
       SeedPrep::kHeadLines,
       4096},
      {"cornell_point_cloud",
       "ReadCornellPointCloudAsRange (its parse; the whole on 1 input in 16)",
       CornellPointCloud,
       {"shared/cornell/01/pcd[0-9][0-9][0-9][0-9].txt", "gen/pcd[0-9][0-9][0-9][0-9].txt"},
       SeedPrep::kHeadLines,
       4096},
      {"supplement_annotation",
       "ReadSupplementAnnotationFile",
       SupplementAnnotation,
       {"shared/cornell_supplement/annotations/pcd02*.txt", "shared/cornell_supplement/annotations/pcd09*.txt"}},
      {"jacquard_grasp",
       "ReadJacquardGraspFile",
       JacquardGrasp,
       {"shared/jacquard/*/*/*_grasps.txt", "gen/*_grasps.txt"}},
      {"predictions",
       "LoadPredictions",
       PredictionsFile,
       {"data/models/*/study_image/fold_0/test_predictions.json", "gen/predictions/*.json"},
       SeedPrep::kCopy,
       24 * 1024},
      {"refined_grasps",
       "LoadPredictions + PlanTargets (grasp plan)",
       RefinedGrasps,
       {"gen/refined/*.json"},
       SeedPrep::kCopy,
       32 * 1024},
      {"split", "LoadSplit", SplitFile, {"data/models/*/study_*/split.json", "gen/split/*.json"}},
      {"eval_report",
       "LoadEvalReport (--merge)",
       EvalReportFile,
       {"data/models/*/study_image/report.json", "gen/eval/*.json"}},
      {"intrinsics",
       "LoadIntrinsics",
       IntrinsicsFile,
       {"shared/rgbd_real/*/intrinsics*.json", "data/scenes/intrinsics.json"}},
      {"camera_file",
       "LoadCameraFile",
       CameraFileFile,
       {"shared/rgbd_real/*/intrinsics*.json", "shared/rgbd_real/*/camera_params.json", "data/scenes/intrinsics.json",
        "gen/camera/*.json"}},
      {"gripper", "LoadGripper", GripperFile, {"data/grippers/*.json", "gen/gripper/*.json"}},
      {"recording", "LoadRecording", RecordingFile, {"data/calibration/dobot_recording.json", "gen/recording/*.json"}},
      {"recording_with_corners",
       "LoadRecordingWithCorners (grasp calibrate)",
       RecordingWithCorners,
       {"data/calibration/dobot_recording.json", "gen/recording/*.json"}},
      {"calibration",
       "LoadCalibration",
       CalibrationFile,
       {"data/calibration/dobot_eye_to_hand.json", "gen/calibration/*.json"}},
      {"targets", "LoadTargets", TargetsFile, {"gen/targets/*.json"}, SeedPrep::kCopy, 32 * 1024},
      {"ros_camera_info",
       "ReadRosCameraInfo",
       RosCameraInfo,
       {"shared/handeye/koide_st_handeye_graph/calibration_data/*.yaml"}},
      {"opencv_camera",
       "ReadOpenCvCamera",
       OpenCvCamera,
       {"shared/handeye/koide_st_handeye_graph/calibration_data/*.yaml"},
       SeedPrep::kOpenCvCamera},
      {"visp_camera",
       "ReadVispCamera",
       VispCamera,
       {"shared/handeye/visp_franka/*/*/*/*/*.xml", "shared/handeye/visp_franka/*/*/*/*.xml"}},
      {"visp_pose",
       "ReadVispPose (ImportVisp)",
       VispPose,
       {"shared/handeye/visp_franka/apps/calibration/hand-eye/*/franka_pose_rPe_*.yaml",
        "shared/handeye/visp_franka/legacy_b678d104/tutorial/calibration/pose_fPe_*.yaml"}},
      {"koide_pose",
       "ReadMatrixText (ImportKoide)",
       KoidePose,
       {"shared/handeye/koide_st_handeye_graph/calibration_data/calib_a/*_pose.csv",
        "shared/handeye/koide_st_handeye_graph/calibration_data/20230920/*.csv"}},
      {"open3dv_params",
       "ReadOpen3dvParams (ImportOpen3dv)",
       Open3dvParams,
       {"shared/handeye/open3dv_yaskawa/*/param.txt"}},
      {"open3dv_pose", "ReadOpen3dvPose (ImportOpen3dv)", Open3dvPose, {"shared/handeye/open3dv_yaskawa/*/pos*.txt"}},
      {"depth_png",
       "ReadDepth, ReadDepthFrame (16-bit PNG)",
       DepthPng,
       {"shared/rgbd_real/ucn_demo/00000[0-2]-depth.png", "shared/rgbd_real/arc_suction/test-image.depth.png",
        "shared/rgbd_real/graspnet_baseline/depth.png", "data/scenes/pcd5000d.png"},
       SeedPrep::kDepthCrop,
       16 * 1024,
       true},
      {"depth_tiff",
       "ReadDepth, ReadDepthFrame (float TIFF)",
       DepthTiff,
       {"shared/cornell/01/pcd010[0-2]d.tiff", "shared/jacquard/*/*/0_*_perfect_depth.tiff"},
       SeedPrep::kDepthCrop,
       16 * 1024,
       true},
      {"depth_npy",
       "ReadDepth, ReadDepthFrame, ReadNpy (.npy)",
       DepthNpy,
       {"shared/rgbd_real/gqcnn_primesense/*/depth_[0-2].npy"},
       SeedPrep::kDepthCrop,
       16 * 1024,
       true},
      {"mat_file",
       "ReadMatFile (meta.mat)",
       MatFileBytes,
       {"shared/rgbd_real/graspnet_baseline/meta.mat"},
       SeedPrep::kCopy,
       64 * 1024,
       true},
      {"dobot_decode", "DecodeOne, Decoder (Dobot serial protocol)", DobotDecode, {"gen/dobot/*.bin"}},
#ifdef GRASP_FUZZ_WITH_TORCH
      {"train_config",
       "LoadTrainConfig",
       TrainConfigFile,
       {"data/models/*/train_config.json", "data/models/*/*_config.json"}},
      {"model",
       "LoadModel, Detector::Load (libtorch archive)",
       ModelFile,
       {"gen/model/*.pt"},
       SeedPrep::kSmallModel,
       256 * 1024,
       true},
#endif
  };
  return targets;
}

const FuzzTarget* FindTarget(const std::string& name) {
  for (const FuzzTarget& t : Targets())
    if (name == t.name) return &t;
  return nullptr;
}

}  // namespace grasp::fuzz
