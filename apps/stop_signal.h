#pragma once

// Stopping a long run cleanly (vloc odometry, vloc localize): SIGINT and SIGTERM only set a flag
// that the frame loop reads between frames (frame_loop.h), so the run writes what it computed
// before it exits; main() then exits with StopExitCode().

namespace vloc::apps {

// SIGINT and SIGTERM set the stop flag from now on; a second one ends the process at once (the
// default action is restored when the first arrives).
void InstallStopSignalHandlers();
// The signal that asked the run to stop, 0 when none did.
int StopSignal();
// The exit code of a run stopped by a signal: 128 + its number (130 for SIGINT, 143 for
// SIGTERM), as shells report a process killed by it; 0 when no signal arrived.
int StopExitCode();
// "SIGINT", "SIGTERM" or "a signal".
const char* StopSignalName(int signal);

}  // namespace vloc::apps
