#include <grasp/arm/execute.h>

#include <atomic>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <thread>

#include <grasp/arm/sim_arm.h>
#include <grasp/core/io_util.h>

namespace grasp::arm {

PlannedGrasp SelectGrasp(const Targets& t, const std::optional<std::string>& image, int rank) {
  if (rank < 0) throw InputError("rank must be >= 0");
  if (!image) {
    for (const auto& im : t.images)
      if (const std::vector<PlannedGrasp> planned = pipeline::PlannedGrasps(im); !planned.empty()) {
        if (rank >= static_cast<int>(planned.size()))
          throw InputError(t.path + ": image " + im.id + " has " + std::to_string(planned.size()) +
                           " planned grasp(s); rank " + std::to_string(rank) + " does not exist");
        return planned[rank];
      }
    throw InputError(t.path + ": no image has a planned grasp (every grasp was rejected; see its reasons)");
  }
  for (const auto& im : t.images)
    if (im.id == *image) {
      const std::vector<PlannedGrasp> planned = pipeline::PlannedGrasps(im);
      if (planned.empty()) throw InputError(t.path + ": image " + *image + " has no planned grasp");
      if (rank >= static_cast<int>(planned.size()))
        throw InputError(t.path + ": image " + *image + " has " + std::to_string(planned.size()) +
                         " planned grasp(s); rank " + std::to_string(rank) + " does not exist");
      return planned[rank];
    }
  throw InputError(t.path + ": no image " + *image);
}

std::vector<std::string> CheckWaypoints(const PlannedGrasp& g, const Targets& t) {
  std::vector<std::string> problems;
  const Waypoint* grasp = nullptr;
  for (const Waypoint& w : g.waypoints)
    if (w.name == "grasp") grasp = &w;
  for (const Waypoint& w : g.waypoints) {
    const std::string at = w.name + ": ";
    try {
      kinematics::CheckJointLimits(w.joints, t.options.arm);
    } catch (const InputError& e) {
      problems.push_back(at + e.what());
    }
    const kinematics::DobotPose fk = kinematics::ForwardKinematics(w.joints, t.options.arm);
    const double d = std::sqrt(std::pow(fk.x_mm - w.pose.x_mm, 2) + std::pow(fk.y_mm - w.pose.y_mm, 2) +
                               std::pow(fk.z_mm - w.pose.z_mm, 2));
    if (d > 0.5) {
      std::ostringstream m;
      m << at << "its joints give a tool point " << d << " mm from its (x, y, z): the file is inconsistent";
      problems.push_back(m.str());
    }
    const double radius = std::hypot(w.pose.x_mm, w.pose.y_mm);
    const Workspace& ws = t.options.workspace;
    if (radius < ws.radius_min_mm || radius > ws.radius_max_mm || w.pose.z_mm < ws.z_min_mm ||
        w.pose.z_mm > ws.z_max_mm) {
      std::ostringstream m;
      m << at << "outside the workspace (radius " << radius << " mm, z " << w.pose.z_mm << " mm; allowed radius "
        << ws.radius_min_mm << "-" << ws.radius_max_mm << ", z " << ws.z_min_mm << "-" << ws.z_max_mm << ")";
      problems.push_back(m.str());
    }
    if (grasp && &w != grasp && w.pose.z_mm < grasp->pose.z_mm - 1e-6)
      problems.push_back(at + "lower than the grasp itself (it must approach and leave from above)");
  }
  if (!grasp) problems.push_back("no waypoint named grasp");
  if (!g.fingers_above_table_mm) {
    problems.push_back("the fingers' height above the table is unknown: the table check cannot be made");
  } else if (*g.fingers_above_table_mm < t.options.table_clearance_mm) {
    std::ostringstream m;
    m << "the fingers end " << *g.fingers_above_table_mm << " mm above the table, less than the clearance "
      << t.options.table_clearance_mm << " mm";
    problems.push_back(m.str());
  }
  return problems;
}

CheckedGrasp SelectAndCheckGrasp(const ExecuteRequest& request) {
  const Targets t = LoadTargets(request.targets);
  CheckedGrasp c;
  c.grasp =
      SelectGrasp(t, request.image.empty() ? std::nullopt : std::optional<std::string>(request.image), request.rank);
  c.problems = CheckWaypoints(c.grasp, t);
  return c;
}

std::string FormatWaypoints(const PlannedGrasp& g) {
  std::ostringstream o;
  const auto fixed = [](double v) {
    std::ostringstream f;
    f << std::fixed << std::setprecision(2) << v;
    return f.str();
  };
  o << "grasp " << g.index << " of image " << g.image_id << ":\n";
  for (const Waypoint& w : g.waypoints)
    o << "  " << std::left << std::setw(10) << w.name << " (" << fixed(w.pose.x_mm) << ", " << fixed(w.pose.y_mm)
      << ", " << fixed(w.pose.z_mm) << ") mm  r " << fixed(w.pose.r_deg) << " deg  J " << fixed(w.joints.j1_deg) << " "
      << fixed(w.joints.j2_deg) << " " << fixed(w.joints.j3_deg) << " " << fixed(w.joints.j4_deg) << "  gripper "
      << w.gripper << "\n";
  return o.str();
}

std::string FormatProblems(const std::vector<std::string>& problems) {
  std::string s;
  for (const std::string& p : problems) s += "error: " + p + "\n";
  return s + "nothing sent: the grasp fails " + std::to_string(problems.size()) + " check(s)\n";
}

ExecuteReport ExecuteOnPort(const PlannedGrasp& g, const ExecuteRequest& request) {
  if (request.port.empty()) throw InputError("--port is required unless --dry-run");
  ExecuteReport r;
  r.log_path = request.LogPath();
  ArmLink link(request.port, r.log_path, ClientOptions::WithAnswerTimeout(request.answer_timeout_ms));
  r.result = Execute(link.client, g, request.run);
  try {
    link.log.ThrowIfFailed();
  } catch (const OutputError& e) {
    r.log_error = e;
  }
  return r;
}

std::string FormatStop(const ExecuteReport& r) {
  std::string s = "error: stopped at " + r.result.failed_step + ": " + r.result.cause + "\n" +
                  (r.result.queue_stopped ? "the arm's queue was force-stopped"
                                          : "the force stop could not be confirmed: use the emergency stop") +
                  " (log " + r.log_path + ")\n";
  if (r.log_error) s += std::string("error: ") + r.log_error->what() + "\n";
  return s;
}

ExecuteResult Execute(DobotClient& arm, const PlannedGrasp& g, const ExecuteOptions& opt) {
  ExecuteResult res;
  std::string step = "start";
  auto say = [&](const std::string& s) {
    if (opt.on_step) opt.on_step(s);
  };
  const auto move_timeout = std::chrono::milliseconds(static_cast<long>(opt.move_timeout_s * 1000));
  const auto grip_timeout = std::chrono::milliseconds(static_cast<long>(opt.gripper_timeout_s * 1000));
  try {
    const std::vector<int> alarms = ActiveAlarms(arm.GetAlarms());
    if (!alarms.empty()) {
      std::string names;
      for (int a : alarms) names += (names.empty() ? "" : ", ") + AlarmName(a);
      if (!opt.clear_alarms)
        throw AlarmError("alarms present before the start: " + names + " (check the arm, then clear them)", alarms);
      say("clearing alarms present before the start: " + names);
      arm.ClearAlarms();
    }
    arm.ClearQueue();
    arm.SetJointParams(PtpJointParams{});
    const float pct = static_cast<float>(opt.speed_pct);
    arm.SetCommonParams({pct, pct});
    arm.StartQueue();
    if (opt.home) {
      step = "home";
      say("homing");
      arm.WaitForIndex(arm.Home(), move_timeout + std::chrono::seconds(30), opt.cancelled);
    }
    auto gripper = [&](bool grip) {
      step = grip ? "close gripper" : "open gripper";
      say(step);
      arm.WaitForIndex(arm.Gripper(true, grip), grip_timeout, opt.cancelled);
    };
    bool first = true;
    for (const Waypoint& w : g.waypoints) {
      step = w.name;
      if (w.gripper == "open" && first) gripper(false);
      step = w.name;
      PtpCmd c;
      c.mode = first ? PtpMode::kMovjXyz : PtpMode::kMovlXyz;  // joint move to the pre-grasp, straight lines after
      c.x = static_cast<float>(w.pose.x_mm), c.y = static_cast<float>(w.pose.y_mm);
      c.z = static_cast<float>(w.pose.z_mm), c.r = static_cast<float>(w.pose.r_deg);
      say(w.name + ": " + (first ? "MOVJ" : "MOVL") + " to (" + std::to_string(c.x) + ", " + std::to_string(c.y) +
          ", " + std::to_string(c.z) + ") mm, r " + std::to_string(c.r) + " deg");
      arm.WaitForIndex(arm.Ptp(c), move_timeout, opt.cancelled);
      const Pose p = arm.GetPose();
      WaypointResult r;
      r.name = w.name;
      r.target = w.pose;
      r.reported = p;
      r.error_mm =
          std::sqrt(std::pow(p.x - w.pose.x_mm, 2) + std::pow(p.y - w.pose.y_mm, 2) + std::pow(p.z - w.pose.z_mm, 2));
      std::ostringstream m;
      m.precision(3);
      m << std::fixed << w.name << ": reached (" << p.x << ", " << p.y << ", " << p.z << ") mm, r " << p.r << " deg; "
        << r.error_mm << " mm from the target";
      say(m.str());
      if (r.error_mm > opt.tolerance_mm) {
        std::ostringstream e;
        e.precision(3);
        e << std::fixed << "the arm reports (" << p.x << ", " << p.y << ", " << p.z << ") mm, " << r.error_mm
          << " mm from the target (" << w.pose.x_mm << ", " << w.pose.y_mm << ", " << w.pose.z_mm
          << "), more than the tolerance " << opt.tolerance_mm
          << " mm: a mis-homed joint, a wrong tool offset or a collision; home the arm and check it";
        throw std::runtime_error(e.str());
      }
      res.reached.push_back(r);
      if (w.gripper == "close") gripper(true);
      first = false;
    }
    res.ok = true;
    say("done");
    return res;
  } catch (const std::exception& e) {
    res.failed_step = step;
    res.cause = e.what();
    arm.log().Line("error", "stopping at " + step + ": " + e.what());
    try {
      arm.ForceStopQueue();
      res.queue_stopped = true;
    } catch (const std::exception& e2) {
      res.cause += std::string("; the force stop failed too: ") + e2.what();
    }
    return res;
  }
}

ExecuteResult ExecuteOnSimulatedArm(const PlannedGrasp& g, const std::string& link, const std::string& log_path,
                                    const SimArmOptions& sim, const ExecuteOptions& opt) {
  std::atomic<bool> stop{false}, ready{false};
  std::thread server([&]() { ServeSimArm(link, sim, stop, [&](const std::string&) { ready = true; }); });
  while (!ready) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  ExecuteResult r;
  try {
    SerialPort port(link);
    CommandLog log(log_path);
    DobotClient client(port, log);
    r = Execute(client, g, opt);
    log.ThrowIfFailed();
  } catch (...) {
    stop = true;
    server.join();
    throw;
  }
  stop = true;
  server.join();
  return r;
}

}  // namespace grasp::arm
