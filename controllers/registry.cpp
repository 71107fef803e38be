// The one list of every controller and inner loop that a scenario can name.
#include "controllers/controller.h"
#include "controllers/excitation.h"
#include "controllers/graceful.h"
#include "controllers/kanayama.h"
#include "controllers/lqr_tracking.h"
#include "controllers/mppi.h"
#include "controllers/mpc_ltv.h"
#include "controllers/nmpc.h"
#include "controllers/open_loop.h"
#include "controllers/polar.h"
#include "controllers/pure_pursuit.h"
#include "controllers/regulated_pure_pursuit.h"
#include "controllers/wheel_loops.h"

#include <deque>
#include <mutex>
#include <stdexcept>

namespace trackbench {

const std::vector<ControllerEntry>& controller_registry() {
  static const std::vector<ControllerEntry> registry = {
      open_loop_entry(),
      polar_entry(),
      lqr_tracking_entry(),
      kanayama_entry(),
      pure_pursuit_entry(),
      mpc_ltv_entry(),
      nmpc_entry(),
      mppi_entry(),
      regulated_pure_pursuit_entry(),
      graceful_entry(),
      excitation_entry(),
  };
  return registry;
}

namespace {

// The entries added at run time: a deque keeps their addresses stable as it grows.
template <typename Entry>
struct Added {
  std::mutex mutex;
  std::deque<Entry> entries;
};
Added<ControllerEntry>& added_controllers() {
  static Added<ControllerEntry> added;
  return added;
}
Added<WheelLoopEntry>& added_wheel_loops() {
  static Added<WheelLoopEntry> added;
  return added;
}

template <typename Entry>
const Entry* find_in(const std::vector<Entry>& builtins, Added<Entry>& added, const std::string& name) {
  for (const auto& e : builtins)
    if (e.name == name) return &e;
  const std::lock_guard<std::mutex> lock(added.mutex);
  for (const auto& e : added.entries)
    if (e.name == name) return &e;
  return nullptr;
}

template <typename Entry>
void add_to(const std::vector<Entry>& builtins, Added<Entry>& added, Entry entry, const char* what) {
  if (entry.name.empty()) throw std::invalid_argument(std::string("a ") + what + " needs a name");
  if (!entry.create) throw std::invalid_argument(std::string(what) + " '" + entry.name + "' has no create function");
  for (const auto& e : builtins)
    if (e.name == entry.name)
      throw std::invalid_argument(std::string(what) + " '" + entry.name + "' clashes with the built-in of that name");
  const std::lock_guard<std::mutex> lock(added.mutex);
  for (const auto& e : added.entries)
    if (e.name == entry.name)
      throw std::invalid_argument(std::string(what) + " '" + entry.name + "' is already added by " +
                                  (e.origin.empty() ? std::string("the program") : e.origin));
  added.entries.push_back(std::move(entry));
}

template <typename Entry>
std::vector<std::string> names_in(const std::vector<Entry>& builtins, Added<Entry>& added) {
  std::vector<std::string> out;
  for (const auto& e : builtins) out.push_back(e.name);
  const std::lock_guard<std::mutex> lock(added.mutex);
  for (const auto& e : added.entries) out.push_back(e.name);
  return out;
}

}  // namespace

const ControllerEntry* find_controller(const std::string& name) {
  return find_in(controller_registry(), added_controllers(), name);
}
void add_controller(ControllerEntry entry) {
  add_to(controller_registry(), added_controllers(), std::move(entry), "controller");
}
std::vector<std::string> controller_names() { return names_in(controller_registry(), added_controllers()); }

const std::vector<WheelLoopEntry>& wheel_loop_registry() {
  static const std::vector<WheelLoopEntry> registry = {
      no_wheel_loop_entry(),
      lqr_servo_wheel_loop_entry(),
      pi_wheel_loop_entry(),
  };
  return registry;
}

const WheelLoopEntry* find_wheel_loop(const std::string& name) {
  return find_in(wheel_loop_registry(), added_wheel_loops(), name);
}
void add_wheel_loop(WheelLoopEntry entry) {
  add_to(wheel_loop_registry(), added_wheel_loops(), std::move(entry), "wheel loop");
}
std::vector<std::string> wheel_loop_names() { return names_in(wheel_loop_registry(), added_wheel_loops()); }

}  // namespace trackbench
