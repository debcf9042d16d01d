// What training reads and writes besides the network (trainer.h), without libtorch: samples encoded for the
// network, top-1 accuracy of a detector on them, and the run's log (log.csv, val_accuracy.png).
#include <grasp/detect/net/trainer.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include <grasp/core/image_io.h>
#include <grasp/core/io_util.h>
#include <grasp/core/math.h>
#include <grasp/core/plot.h>

namespace grasp::net {

TrainSample EncodeSample(const Sample& s, const RgbdEncodingOptions& enc) {
  TrainSample t;
  t.id = s.id;
  if (s.rgb_only) {
    // No depth: every pixel "no measurement" (D = 0.5), the black fill outside the turned frame "no image"
    // (R = G = 0 there already, D = 0.5); then back to the original frame's pixel scale.
    const cv::Mat bgr = ReadColor(s.rgb_path);
    std::vector<cv::Mat> bgr_ch, ch(3);
    cv::split(bgr, bgr_ch);
    bgr_ch[2].convertTo(ch[0], CV_32F, 1.0 / 255);
    bgr_ch[1].convertTo(ch[1], CV_32F, 1.0 / 255);
    ch[2] = cv::Mat(bgr.size(), CV_32F, cv::Scalar(kNoImageDepth));  // as EncodeRgbd encodes a hole
    cv::Mat enc_f;
    cv::merge(ch, enc_f);
    enc_f.setTo(cv::Scalar(0, 0, kNoImageDepth), NoImageMask(bgr));
    const double k = 1.0 / s.pixel_scale;
    cv::Mat big;
    cv::resize(enc_f, big, cv::Size(), k, k, cv::INTER_LINEAR);
    big.convertTo(t.encoded, CV_8UC3, 255.0);
    t.source.fill_no_image = true;
    t.source.max_shift_px = kPreCutViewShiftPx;
    for (const LabelledGrasp& g : s.positives) {
      GraspRect r = g.rect;
      r.x *= k, r.y *= k, r.w *= k, r.h *= k;
      t.positives.push_back(r);
      t.labelled.push_back(MakeLabelled(r));
    }
    return t;
  }
  const cv::Mat bgr = ReadColor(s.rgb_path);
  const cv::Mat depth = LoadSampleDepth(s);
  if (bgr.size() != depth.size()) throw InputError(s.depth_path.string() + ": depth size differs from the colour's");
  EncodeRgbd(bgr, depth, enc).convertTo(t.encoded, CV_8UC3, 255.0);
  t.labelled = s.positives;
  for (const LabelledGrasp& g : s.positives) t.positives.push_back(g.rect);
  return t;
}

std::vector<TrainSample> EncodeSamples(const Dataset& ds, const std::vector<std::string>& ids,
                                       const RgbdEncodingOptions& enc) {
  std::vector<TrainSample> out;
  for (const std::string& id : ids) {
    const Sample* s = ds.Find(id);
    if (!s) throw InputError(ds.root.string() + ": no sample " + id);
    out.push_back(EncodeSample(*s, enc));
  }
  return out;
}

std::vector<TrainSample> EncodeAll(const Dataset& ds, const RgbdEncodingOptions& enc) {
  std::vector<TrainSample> out;
  for (const Sample& s : ds.samples) out.push_back(EncodeSample(s, enc));
  return out;
}

std::array<double, 3> TopOneAccuracy(Detector& det, const std::vector<TrainSample>& samples) {
  static const double kThresholds[3] = {0.25, 0.30, 0.35};
  std::array<double, 3> acc{0, 0, 0};
  if (samples.empty()) return {-1, -1, -1};
  for (const TrainSample& s : samples) {
    const Detection d = det.DetectEncoded(s.encoded);
    for (int t = 0; t < 3; ++t) {
      MetricOptions mo;
      mo.iou_threshold = kThresholds[t];
      acc[t] += IsCorrectGrasp(d.ranked.front(), s.labelled, mo);
    }
  }
  for (double& a : acc) a /= samples.size();
  return acc;
}

void WriteTrainLog(const std::filesystem::path& run_dir, const std::vector<EpochLog>& log) {
  std::ostringstream csv;
  csv << "epoch,loss,coord,confidence,no_object,angle,intermediate,lr,seconds,val_acc_025,val_acc_030,val_acc_035\n";
  PlotSeries s{"val IoU 0.25", {}, {}};
  for (const EpochLog& e : log) {
    csv << e.epoch << ',' << e.loss << ',' << e.coord << ',' << e.confidence << ',' << e.no_object << ',' << e.angle
        << ',' << e.intermediate << ',' << e.lr << ',' << e.seconds;
    for (double a : e.val_accuracy) csv << ',' << (a < 0 ? std::string() : std::to_string(a));
    csv << '\n';
    if (e.val_accuracy[0] >= 0) s.x.push_back(e.epoch), s.y.push_back(100 * e.val_accuracy[0]);
  }
  WriteFileAtomic(run_dir / "log.csv", csv.str());
  if (!s.x.empty()) {
    PlotOptions po;
    po.title = "validation top-1 accuracy";
    WriteImageAtomic(run_dir / "val_accuracy.png", DrawLinePlot({s}, po));
  }
}

std::vector<EpochLog> ReadTrainLog(const std::filesystem::path& log_csv) {
  const std::string where = log_csv.string();
  std::istringstream csv(ReadTextFile(log_csv));
  const auto cells = [](const std::string& line) {
    std::vector<std::string> c;
    std::stringstream ls(line);
    for (std::string v; std::getline(ls, v, ',');) c.push_back(v);
    if (!line.empty() && line.back() == ',') c.push_back("");  // getline drops a last empty cell
    return c;
  };
  std::string line;
  if (!std::getline(csv, line)) throw InputError(where + ": empty (no header line)");
  const std::vector<std::string> header = cells(line);
  const auto column = [&](const std::string& name) -> size_t {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) throw InputError(where + ": no column \"" + name + "\"");
    return static_cast<size_t>(it - header.begin());
  };
  const size_t c_epoch = column("epoch"), c_loss = column("loss"), c_coord = column("coord");
  const size_t c_conf = column("confidence"), c_noobj = column("no_object"), c_angle = column("angle");
  const size_t c_mid = column("intermediate"), c_lr = column("lr"), c_sec = column("seconds");
  const size_t c_val[3] = {column("val_acc_025"), column("val_acc_030"), column("val_acc_035")};
  std::vector<EpochLog> log;
  for (int n = 2; std::getline(csv, line); ++n) {
    if (line.empty()) continue;
    const std::vector<std::string> c = cells(line);
    const auto num = [&](size_t i, double empty_value) {
      if (i >= c.size() || c[i].empty()) return empty_value;
      try {
        return std::stod(c[i]);
      } catch (const std::exception&) {
        throw InputError(where + ": line " + std::to_string(n) + ": \"" + header[i] + "\" is not a number");
      }
    };
    EpochLog e;
    e.epoch = static_cast<int>(num(c_epoch, 0));
    e.loss = num(c_loss, 0), e.coord = num(c_coord, 0), e.confidence = num(c_conf, 0);
    e.no_object = num(c_noobj, 0), e.angle = num(c_angle, 0), e.intermediate = num(c_mid, 0);
    e.lr = num(c_lr, 0), e.seconds = num(c_sec, 0);
    for (int t = 0; t < 3; ++t) e.val_accuracy[t] = num(c_val[t], -1);
    log.push_back(e);
  }
  return log;
}

}  // namespace grasp::net
