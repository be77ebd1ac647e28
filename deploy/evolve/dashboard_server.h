#pragma once
/// @file
/// DashboardServer: `evolve monitor --http PORT`, the live dashboard in a browser (issue 18
/// §2). It serves, from a RunMonitor (which the caller keeps feeding from LCM):
///   /           the page: every process (role, host, state, version, throughput, heartbeat
///               age), the run's iteration, stage and horizon, curves of mean reward, critic
///               calls and rollouts/s over iterations, and the actors' latest camera frames;
///               it draws the state it was served with at once, then polls /api/state;
///   /api/state  RunMonitor::Snapshot() as JSON;
///   /frame      ?run=R&sender=S: that actor's latest JPEG.
/// HTTP is cpp-httplib's (Debian's libcpp-httplib-dev), on a thread of its own; the page
/// writes every value with textContent (nothing from the network becomes markup). Bound to
/// 127.0.0.1 unless told otherwise.

#include <memory>
#include <string>
#include <thread>

namespace httplib {
class Server;
}

namespace evolve::cli {

class RunMonitor;

class DashboardServer {
 public:
  /// `monitor` must outlive the server.
  explicit DashboardServer(const RunMonitor* monitor);
  ~DashboardServer();
  /// Binds and starts serving on its thread. Returns "" or why it could not bind.
  std::string Start(const std::string& address, int port);
  /// Stops serving and joins the thread (also done by the destructor).
  void Stop();

 private:
  const RunMonitor* monitor_;
  std::unique_ptr<httplib::Server> server_;
  std::thread thread_;
};

/// The page, with `state` (a Snapshot) embedded for its first draw.
std::string DashboardPage(const std::string& state_json);

}  // namespace evolve::cli
