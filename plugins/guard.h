// Running a controller that trackbench did not build (a C++ plugin, a Python file) so that its
// failure ends the run, not the program (issue 22, item 6). guard_controller_entry() wraps an
// entry's create: the controller it makes runs all of its code (create, reset, step, its
// destructor) on a worker thread of its own, and the run's thread waits for each call:
//   * every exception is caught, std::exception or not (a thrown int), and becomes a
//     ControllerFailure naming the controller: the run ends with status controller_error;
//   * reset and step have a deadline (control.step_timeout_s, ControllerSetup::step_timeout_s);
//     past it the call throws ControllerTimeout and the run ends with status controller_timeout.
//     A thread cannot be killed: it is left running (abandoned_controller_threads() counts it),
//     and the program, once its outputs are written, ends with _exit so that no destructor waits
//     for it;
//   * the run's stop flag (SIGINT, set for the thread by RunStopScope) is looked at while the
//     call runs: it throws ControllerInterrupted and the thread is left the same way;
//   * a crash (SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT) on the worker while the controller's code
//     runs writes one line naming the controller and the tick, removes the temporaries that
//     register_temporary() listed, and re-raises the signal with its default action: the process
//     ends as it would have, without leaving `.trajectory.csv.tmp` behind.
// The built-in controllers are trusted and are never wrapped (a step costs them no thread switch).
#pragma once

#include <atomic>
#include <functional>
#include <stdexcept>
#include <string>
#include <thread>

#include "controllers/controller.h"

namespace trackbench {

// A guarded controller's reset or step did not return within its deadline.
class ControllerTimeout : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The run's stop flag was set while a guarded controller's code ran.
class ControllerInterrupted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct GuardSettings {
  // The controller as messages name it: "controller 'crash_step' (plugin /abs/faulty.so)".
  std::string label;
  // Whether the messages of the exceptions the code throws start with `label` and the function
  // ("...: step() threw std::runtime_error: boom"). False for Python's controllers, whose
  // ControllerFailures already name the class, file and line.
  bool label_exceptions = true;
  // Runs the caller's wait for the worker; empty: runs it as it is. Python's controllers release
  // the GIL around it when the caller holds it (the worker's call needs the GIL).
  std::function<void(const std::function<void()>& wait)> around_wait;
  // Called once when the worker is left running (its pthread), on the run's thread; must not
  // block. Python's controllers ask the interpreter to raise SystemExit in it, so that a step
  // stuck in Python code ends and the interpreter can later finalise.
  std::function<void(std::thread::native_handle_type worker)> on_abandon;
};

// The entry with its create wrapped as above (name, params and check unchanged).
ControllerEntry guard_controller_entry(ControllerEntry entry, GuardSettings settings);

// The stop flag guarded controllers created or called on this thread look at while they wait
// (run_scenario sets the run's for its duration). nullptr: none.
class RunStopScope {
 public:
  explicit RunStopScope(const std::atomic<bool>* stop);
  ~RunStopScope();
  RunStopScope(const RunStopScope&) = delete;
  RunStopScope& operator=(const RunStopScope&) = delete;

 private:
  const std::atomic<bool>* previous_;
};

// How many worker threads were left running in this process (a call past its deadline, or
// interrupted). When not 0 the program ends with _exit after writing its outputs: returning from
// main would run the destructors of objects such a thread may still use.
int abandoned_controller_threads();
// Of those, the ones whose call has still not returned.
int abandoned_controller_calls_running();

// A temporary file (an output being written) that a crash in a guarded controller removes before
// the process dies. Registered paths are kept in fixed storage the signal handler can read; at
// most 256 at once (more are not removed on a crash, nothing else changes). Thread-safe.
void register_temporary(const std::string& path);
void unregister_temporary(const std::string& path);

}  // namespace trackbench
