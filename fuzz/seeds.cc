// fuzz_seeds: the seed corpora of the fuzz targets, made at run time from the real files (never committed).
//   fuzz_seeds list                              every target: "NAME image|text READER"
//   fuzz_seeds gen SHARED GEN                    writes into GEN what the toolkit's own writers make from real
//                                                files: Dobot packets, a Cornell point cloud, Jacquard labels,
//                                                small model files (torch builds)
//   fuzz_seeds corpus NAME SHARED DATA GEN OUT   the seeds of target NAME into OUT; prints "SEEDS LARGEST_BYTES"
// Seed globs (harnesses.cc) start with the root they are under: shared/, data/ or gen/.
#include <glob.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <grasp/arm/dobot_protocol.h>
#include <grasp/calibrate/importers.h>
#include <grasp/core/image_io.h>
#include <grasp/core/io_util.h>
#include <grasp/core/npy.h>
#include <grasp/detect/dataset.h>
#ifdef GRASP_FUZZ_WITH_TORCH
#include <grasp/core/math.h>
#include <grasp/detect/net/model_file.h>
#endif

#include "harnesses.h"

namespace fs = std::filesystem;
using grasp::fuzz::FuzzTarget;
using grasp::fuzz::SeedPrep;

namespace {

std::vector<std::string> Glob(const std::string& pattern) {
  std::vector<std::string> out;
  glob_t g{};
  if (glob(pattern.c_str(), 0, nullptr, &g) == 0)
    for (size_t i = 0; i < g.gl_pathc; ++i) out.push_back(g.gl_pathv[i]);
  globfree(&g);
  return out;
}

void Write(const fs::path& p, const std::string& bytes) {
  fs::create_directories(p.parent_path());
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << bytes;
  if (!out) throw std::runtime_error(p.string() + ": cannot write");
}

std::string Bytes(const std::vector<uchar>& b) { return std::string(b.begin(), b.end()); }

// Small windows of a depth image (centre and top-left corner), in the file's own format and element type.
std::vector<std::string> DepthCrops(const fs::path& src) {
  const std::string ext = src.extension().string();
  cv::Mat m = ext == ".npy" ? grasp::ReadNpy(src) : cv::imread(src.string(), cv::IMREAD_UNCHANGED);
  std::vector<std::string> out;
  if (m.empty()) return out;
  for (const cv::Size s : {cv::Size(32, 24), cv::Size(16, 12)}) {
    if (m.cols < s.width || m.rows < s.height) continue;
    for (const cv::Point at : {cv::Point((m.cols - s.width) / 2, (m.rows - s.height) / 2), cv::Point(0, 0)}) {
      const cv::Mat crop = m(cv::Rect(at, s)).clone();
      if (ext == ".npy") {
        const fs::path tmp = fs::temp_directory_path() / ("fuzz_seed_" + std::to_string(::getpid()) + ".npy");
        cv::Mat f;
        crop.convertTo(f, crop.depth() == CV_64F ? CV_64F : CV_32F);
        grasp::WriteNpy(tmp, f);
        out.push_back(grasp::ReadTextFile(tmp));
        fs::remove(tmp);
      } else {
        std::vector<uchar> buf;
        if (cv::imencode(ext, crop, buf)) out.push_back(Bytes(buf));
      }
    }
  }
  return out;
}

// A ROS camera_info file rewritten as OpenCV's own camera files (YAML, XML, JSON).
std::vector<std::string> OpenCvCameras(const fs::path& src) {
  const grasp::CameraFile c = grasp::calibrate::ReadRosCameraInfo(src);
  const cv::Mat k = c.K();
  const cv::Mat d = c.D();
  std::vector<std::string> out;
  for (const char* ext : {".yml", ".xml", ".json"}) {
    cv::FileStorage fs(ext, cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
    fs << "image_width" << c.intrinsics.width << "image_height" << c.intrinsics.height << "camera_matrix" << k
       << "distortion_coefficients" << d;
    out.push_back(fs.releaseAndGetString());
  }
  return out;
}

std::string HeadLines(const std::string& text, size_t max_bytes) {
  if (text.size() <= max_bytes) return text;
  const size_t cut = text.rfind('\n', max_bytes - 1);
  return text.substr(0, cut == std::string::npos ? max_bytes : cut + 1);
}

int Corpus(const FuzzTarget& t, const fs::path& shared, const fs::path& data, const fs::path& gen,
           const fs::path& out) {
  fs::create_directories(out);
  size_t count = 0, largest = 0;
  auto add = [&](const std::string& bytes) {
    if (bytes.empty() || bytes.size() > t.max_seed_bytes) return;
    Write(out / ("seed_" + std::to_string(count++)), bytes);
    largest = std::max(largest, bytes.size());
  };
  for (const std::string g : t.seeds) {
    const std::string root = g.substr(0, g.find('/')), rest = g.substr(g.find('/') + 1);
    const fs::path base = root == "shared" ? shared : root == "data" ? data : gen;
    for (const std::string& f : Glob((base / rest).string())) {
      try {
        switch (t.prep) {
          case SeedPrep::kCopy:
          case SeedPrep::kSmallModel:
            add(grasp::ReadTextFile(f));
            break;
          case SeedPrep::kHeadLines:
            add(HeadLines(grasp::ReadTextFile(f), t.max_seed_bytes));
            break;
          case SeedPrep::kDepthCrop:
            for (const std::string& s : DepthCrops(f)) add(s);
            break;
          case SeedPrep::kOpenCvCamera:
            for (const std::string& s : OpenCvCameras(f)) add(s);
            break;
        }
      } catch (const std::exception& e) {
        std::cerr << "fuzz_seeds: " << f << ": left out: " << e.what() << "\n";
      }
    }
  }
  std::cout << count << " " << largest << "\n";
  return 0;
}

// Files the toolkit's own writers make, for the readers whose real inputs are missing from ../shared/data.
int Generate(const fs::path& shared, const fs::path& gen) {
  // The arm's link: every command the toolkit sends, and answers of the sizes the arm gives.
  namespace arm = grasp::arm;
  int n = 0;
  auto packet = [&](arm::CommandId id, bool write, bool queued, arm::Bytes params) {
    arm::Packet p;
    p.id = static_cast<uint8_t>(id), p.write = write, p.queued = queued, p.params = std::move(params);
    const arm::Bytes b = arm::Encode(p);
    Write(gen / "dobot" / ("packet_" + std::to_string(n++) + ".bin"), std::string(b.begin(), b.end()));
  };
  packet(arm::CommandId::kGetPose, false, false, {});
  packet(arm::CommandId::kGetPose, false, false,
         arm::ParamWriter().F32(200).F32(0).F32(50).F32(0).F32(0).F32(30).F32(40).F32(0).bytes());
  packet(arm::CommandId::kGetAlarmsState, false, false, arm::Bytes(16, 0));
  packet(arm::CommandId::kSetPtpCmd, true, true, arm::ParamWriter().U8(1).F32(200).F32(10).F32(30).F32(5).bytes());
  packet(arm::CommandId::kSetPtpCmd, true, true, arm::ParamWriter().U64(42).bytes());
  packet(arm::CommandId::kSetPtpJointParams, true, false, arm::Bytes(32, 0));
  packet(arm::CommandId::kSetPtpCommonParams, true, false, arm::ParamWriter().F32(50).F32(50).bytes());
  packet(arm::CommandId::kSetEndEffectorGripper, true, true, arm::ParamWriter().U8(1).U8(1).bytes());
  packet(arm::CommandId::kGetQueuedCmdCurrentIndex, false, false, arm::ParamWriter().U64(7).bytes());

  // A Cornell point cloud (PCD ASCII, x y z in mm, rgb, pixel index) from a window of a real range image.
  for (const std::string& tiff : Glob((shared / "cornell/01/pcd0100d.tiff").string())) {
    const cv::Mat d = grasp::ReadDepth(tiff);
    std::ostringstream os;
    os << "# .PCD v.7 - Point Cloud Data file format\nFIELDS x y z rgb index\nSIZE 4 4 4 4 4\nTYPE F F F F U\n"
          "COUNT 1 1 1 1 1\nWIDTH 48\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 48\nDATA ascii\n";
    for (int r = 236; r < 242; ++r)
      for (int c = 316; c < 324; ++c) {
        const double z = d.at<float>(r, c) * 1000.0;
        os << (c - 320) * z / 585.0 << " " << (r - 240) * z / 585.0 << " " << z << " 4.2108e+06 " << r * 640 + c
           << "\n";
      }
    Write(gen / "pcd0100.txt", os.str());
  }
  // Jacquard labels ("x;y;theta;w;h", theta clockwise in degrees) from real Cornell rectangles.
  for (const std::string& cpos : Glob((shared / "cornell/01/pcd010[0-4]cpos.txt").string())) {
    std::ostringstream os;
    for (const grasp::LabelledGrasp& g : grasp::ReadCornellRectFile(cpos).rects)
      os << g.rect.x << ";" << g.rect.y << ";" << -g.rect.theta * 180 / grasp::kPi << ";" << g.rect.w << ";" << g.rect.h
         << "\n";
    Write(gen / (fs::path(cpos).stem().string() + "_grasps.txt"), os.str());
  }
#ifdef GRASP_FUZZ_WITH_TORCH
  // Model files of tiny networks, written by the toolkit's own writer (the shipped ones are megabytes).
  namespace net = grasp::net;
  int m = 0;
  for (const net::AngleHead head : {net::AngleHead::kCls, net::AngleHead::kReg}) {
    net::ModelMeta meta;
    meta.net.width = 0.01;  // the narrowest layers the network builds
    meta.net.rem_channels = 8;
    meta.net.angle_head = head;
    meta.net.rem = head == net::AngleHead::kReg;
    net::GraspNet model(meta.net);
    net::SaveModel(gen / "model" / ("tiny_" + std::to_string(m++) + ".pt"), model, meta);
  }
#endif
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> a(argv + 1, argv + argc);
  try {
    if (a.size() == 1 && a[0] == "list") {
      for (const FuzzTarget& t : grasp::fuzz::Targets())
        std::cout << t.name << " " << (t.image ? "image" : "text") << " " << t.reader << "\n";
      return 0;
    }
    if (a.size() == 3 && a[0] == "gen") return Generate(a[1], a[2]);
    if (a.size() == 6 && a[0] == "corpus") {
      const FuzzTarget* t = grasp::fuzz::FindTarget(a[1]);
      if (!t) {
        std::cerr << "fuzz_seeds: no target " << a[1] << "\n";
        return 2;
      }
      return Corpus(*t, a[2], a[3], a[4], a[5]);
    }
  } catch (const std::exception& e) {
    std::cerr << "fuzz_seeds: " << e.what() << "\n";
    return 1;
  }
  std::cerr << "usage: fuzz_seeds list | gen SHARED GEN | corpus NAME SHARED DATA GEN OUT\n";
  return 2;
}
