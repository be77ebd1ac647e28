#pragma once
/// @file
/// Clean shutdown for process mains: SIGINT and SIGTERM set a flag that the main loop
/// polls (its waits are bounded, so it notices within one timeout). Async-signal-safe.

namespace evolve {

/// Installs the handlers; call once from main.
void InstallStopSignals();
/// True once SIGINT or SIGTERM arrived.
bool StopRequested();

}  // namespace evolve
