// fras psm: a simulated PSM node serving a dVRK 2.x PSM's CRTK topics (src/ros/psm_node.hpp).

#include "command.hpp"
#include "core/errors.hpp"
#include "signals.hpp"
#ifdef FRAS_HAVE_ROS
#include "ros/psm_node.hpp"
#endif

#include <fmt/format.h>

#include <memory>

namespace fras::cli {

namespace {

struct PsmOptions {
  std::string ros_namespace = "/PSM1";
  double rate_hz = 100.0;
  double connect_timeout_s = 3.0;
};

int run_psm(const PsmOptions& o) {
#ifdef FRAS_HAVE_ROS
  const InterruptGuard interrupt;
  ros::run_psm_node({o.ros_namespace, o.rate_hz, o.connect_timeout_s}, interrupt.flag());
  return kExitOk;
#else
  (void)o;
  throw InputError("fras psm: this fras was built without ROS 1 (scripts/setup.sh installs it; rebuild)");
#endif
}

}  // namespace

void add_psm_command(CLI::App& app, Handler& handler) {
  auto o = std::make_shared<PsmOptions>();
  CLI::App* command = app.add_subcommand(
      "psm", "A simulated PSM node serving a dVRK 2.x PSM's CRTK topics over ROS 1 (ROS_MASTER_URI)");
  command->add_option("--namespace", o->ros_namespace, "The arm's namespace")->capture_default_str();
  command->add_option("--rate", o->rate_hz, "Kinematics update and publish rate, Hz")->capture_default_str();
  command->add_option("--connect-timeout", o->connect_timeout_s, "Seconds to wait for the ROS master")
      ->capture_default_str();
  command->callback([&handler, o] { handler = [o] { return run_psm(*o); }; });
}

}  // namespace fras::cli
