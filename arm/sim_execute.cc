#include <grasp/arm/sim_execute.h>

#include <iomanip>
#include <sstream>
#include <stdexcept>

#include <grasp/arm/sim_arm.h>
#include <grasp/core/io_util.h>

namespace grasp::arm {

std::optional<ExecuteResult> ExecuteFirstGraspSimulated(const std::filesystem::path& targets,
                                                        const std::filesystem::path& out,
                                                        const std::function<void(const std::string&)>& report) {
  const auto say = [&report](const std::string& s) {
    if (report) report(s);
  };
  const auto t = LoadTargets(targets.string());  // the targets file as execution reads it (execute.h)
  PlannedGrasp g;
  try {
    g = SelectGrasp(t, std::nullopt);
  } catch (const InputError& e) {
    say(std::string("      execute-sim: nothing to execute (") + e.what() + ")");
    return std::nullopt;
  }
  const std::vector<std::string> problems = CheckWaypoints(g, t);
  if (!problems.empty()) throw InputError("execute-sim: " + problems.front());
  SimArmOptions so;
  so.time_scale = 10;
  const ExecuteResult r =
      ExecuteOnSimulatedArm(g, (out / "sim_arm.pty").string(), (out / "execute_sim.jsonl").string(), so);
  // One stream for the whole report, so that each line is formatted as the one before left it.
  std::ostringstream line;
  const auto flush = [&]() {
    say(line.str());
    line.str("");
  };
  line << "      execute-sim: grasp " << g.index << " of " << g.image_id << " on a simulated Dobot Magician";
  flush();
  for (const WaypointResult& w : r.reached) {
    line << "        " << w.name << ": reached (" << std::fixed << std::setprecision(2) << w.reported.x << ", "
         << w.reported.y << ", " << w.reported.z << ") mm, r " << w.reported.r << " deg, " << std::setprecision(3)
         << w.error_mm << " mm from the target";
    flush();
  }
  if (!r.ok) throw std::runtime_error("execute-sim: stopped at " + r.failed_step + ": " + r.cause);
  line << "      execute-sim: done (log " << (out / "execute_sim.jsonl").string() << ")";
  flush();
  return r;
}

}  // namespace grasp::arm
