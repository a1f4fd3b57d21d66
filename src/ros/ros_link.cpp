#include "ros/ros_link.hpp"

#include "core/errors.hpp"
#include "ros/wire.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cstdlib>
#include <thread>

namespace fras::ros {

std::string master_uri() {
  const char* uri = std::getenv("ROS_MASTER_URI");
  return uri && *uri ? std::string(uri) : std::string();
}

void start_node(const std::string& name, double timeout_s) {
  if (wire::started()) return;
  const std::string uri = master_uri();
  if (uri.empty())
    throw InputError(
        "ROS_MASTER_URI is not set: expected the URI of the ROS master (e.g. http://localhost:11311)");
  if (!wire::initialized()) wire::init(name);
  // The master is asked before the node registers: roscpp would otherwise retry for ever.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!wire::master_answers(timeout_s)) {
    if (std::chrono::steady_clock::now() >= deadline)
      throw InputError(fmt::format(
          "no ROS master at {} (ROS_MASTER_URI) within {:g} s: start roscore or the lab's dVRK console first",
          uri, timeout_s));
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  wire::start();
}

void shutdown_node() {
  wire::shutdown();
}

}  // namespace fras::ros
