// Ctrl-C for the commands that drive the arm: once caught, SIGINT and SIGTERM set a flag instead of ending the
// process, so that the loops waiting on the arm (ExecuteOptions::cancelled, SessionOptions::cancelled, ServeSimArm's
// `stop`) see it and stop the arm's queue before the command ends. The handlers are installed without SA_RESTART, so
// that a blocking poll returns and the flag is seen.
#pragma once

#include <atomic>

namespace grasp::arm {

// Installs the handlers (again: harmless) and returns the process's flag, which the first signal sets.
const std::atomic<bool>& CatchInterrupts();
// Whether a caught signal has arrived.
bool Interrupted();

}  // namespace grasp::arm
