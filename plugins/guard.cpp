#include "plugins/guard.h"

#include <cxxabi.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <memory>
#include <mutex>
#include <thread>
#include <typeinfo>
#include <utility>

namespace trackbench {

namespace {

// ---- temporaries a crash removes ------------------------------------------------------------------

// Fixed storage, so that the signal handler reads it without allocating or locking: a slot is
// free (0), being written or cleared by its owner (1), or holds a path (2).
constexpr int kTemporarySlots = 256;
constexpr std::size_t kTemporaryPathMax = 4096;
struct TemporarySlot {
  std::atomic<int> state{0};
  char path[kTemporaryPathMax];
};
TemporarySlot g_temporaries[kTemporarySlots];

void remove_temporaries_from_handler() {
  for (auto& slot : g_temporaries)
    if (slot.state.load(std::memory_order_acquire) == 2) (void)unlink(slot.path);
}

// ---- the crash handler ------------------------------------------------------------------------------

// The line a crash writes, made before each call (the handler only copies it out): head, then the
// signal's name, then tail.
struct CrashText {
  char head[3072] = "";
  char tail[256] = "";
};
// The text of the guarded call running on this thread, or nullptr outside one. Constant-
// initialised, so the handler reads it without any initialisation code running.
thread_local const CrashText* t_crash = nullptr;

constexpr int kCrashSignals[] = {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT};
struct sigaction g_previous[NSIG];

const char* crash_signal_name(int sig) {
  switch (sig) {
    case SIGSEGV: return "SIGSEGV";
    case SIGBUS: return "SIGBUS";
    case SIGFPE: return "SIGFPE";
    case SIGILL: return "SIGILL";
    case SIGABRT: return "SIGABRT";
    default: return "a signal";
  }
}

void write_all(const char* text) {
  std::size_t left = std::strlen(text);
  while (left > 0) {
    const ssize_t n = write(STDERR_FILENO, text, left);
    if (n <= 0) return;
    text += n;
    left -= static_cast<std::size_t>(n);
  }
}

// Only async-signal-safe calls (write, unlink, sigaction, raise). Outside a guarded call the
// previous action (the default, or a sanitizer's) is put back and the signal goes to it, as if
// this handler were not there.
extern "C" void guard_on_crash_signal(int sig, siginfo_t* info, void*) {
  const CrashText* text = t_crash;
  if (text) {
    write_all(text->head);
    write_all(crash_signal_name(sig));
    write_all(text->tail);
    remove_temporaries_from_handler();
    struct sigaction dfl {};
    dfl.sa_handler = SIG_DFL;
    sigemptyset(&dfl.sa_mask);
    sigaction(sig, &dfl, nullptr);
  } else {
    sigaction(sig, &g_previous[sig], nullptr);
  }
  // A fault (si_code > 0: a bad address, a division by zero) happens again when the handler
  // returns, now with the action just restored; a signal that was sent (abort()'s raise, kill)
  // is sent again, delivered when the handler returns.
  if (!info || info->si_code <= 0) raise(sig);
}

void install_crash_handlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    struct sigaction action {};
    action.sa_sigaction = guard_on_crash_signal;
    action.sa_flags = SA_SIGINFO | SA_ONSTACK;  // a stack overflow leaves no stack but the alternate one
    sigemptyset(&action.sa_mask);
    for (const int sig : kCrashSignals) sigaddset(&action.sa_mask, sig);
    for (const int sig : kCrashSignals) sigaction(sig, &action, &g_previous[sig]);
  });
}

std::atomic<int> g_abandoned{0};
std::atomic<int> g_abandoned_running{0};  // of those, the ones whose call has not returned
thread_local const std::atomic<bool>* t_stop = nullptr;

// "std::runtime_error" from a mangled type name.
std::string demangled(const char* name) {
  int status = 0;
  char* text = abi::__cxa_demangle(name, nullptr, nullptr, &status);
  std::string out = status == 0 && text ? text : name;
  std::free(text);
  return out;
}

std::string tick_text(std::int64_t k, double t) {
  return "tick " + std::to_string(k) + " (t = " + format_value(t) + " s)";
}

// ---- the worker ------------------------------------------------------------------------------------

enum class Call { kCreate, kReset, kStep, kDestroy };

const char* call_name(Call c) {
  switch (c) {
    case Call::kCreate: return "create()";
    case Call::kReset: return "reset()";
    case Call::kStep: return "step()";
    default: return "its destructor";
  }
}

// Everything a call reads and writes lives here, shared by the worker and the guarded controller,
// never on the caller's stack: a call left running past its deadline must find it all still there.
struct WorkerState {
  std::mutex mutex;
  std::condition_variable cv;
  bool posted = false, finished = false, quit = false;
  bool abandoned = false;  // the caller stopped waiting for the call running now
  Call call = Call::kCreate;

  // The call's inputs and results.
  std::function<std::unique_ptr<Controller>(const ParamSet&, const ControllerSetup&)> create;
  ParamSet params;
  ControllerSetup setup;
  Observation obs;
  Command command;
  std::unique_ptr<Controller> controller;
  double horizon_s = 0.0;
  int samples = 0;
  bool failed = false;
  std::string failure;  // the exception's message, with its type and the call when labelled

  std::shared_ptr<const GuardSettings> settings;
  CrashText crash;
};

// The exception in flight, as a message. ControllerFailure (Python's, or a plugin's own) keeps its
// text as the code wrote it, labelled or not as the settings say.
std::string describe_current_exception(const WorkerState& s) {
  const bool label = s.settings->label_exceptions;
  const std::string head = label ? s.settings->label + ": " + call_name(s.call) + " " : "";
  try {
    throw;
  } catch (const ControllerFailure& e) {
    return label ? head + "failed: " + e.what() : e.what();
  } catch (const std::exception& e) {
    return label ? head + "threw " + demangled(typeid(e).name()) + ": " + e.what() : e.what();
  } catch (...) {
    const std::type_info* type = abi::__cxa_current_exception_type();
    const std::string what = type ? demangled(type->name()) : "an unknown type";
    return (label ? head : s.settings->label + ": " + call_name(s.call) + " ") + "threw " + what +
           ", which is not a std::exception";
  }
}

void perform(WorkerState& s) {
  switch (s.call) {
    case Call::kCreate:
      s.controller = s.create(s.params, s.setup);
      if (s.controller) {  // asked once: a plugin's answer is not asked again every tick
        s.horizon_s = s.controller->preview_horizon_s();
        s.samples = s.controller->preview_samples();
      }
      break;
    case Call::kReset: s.controller->reset(s.obs); break;
    case Call::kStep: s.command = s.controller->step(s.obs); break;
    case Call::kDestroy: s.controller.reset(); break;
  }
}

void worker_main(std::shared_ptr<WorkerState> s) {
  // An alternate signal stack, so that a stack overflow in the controller still gets its line.
  constexpr std::size_t kAltStack = 64 * 1024;
  std::unique_ptr<char[]> alt(new char[kAltStack]);
  stack_t ss{};
  ss.ss_sp = alt.get();
  ss.ss_size = kAltStack;
  (void)sigaltstack(&ss, nullptr);

  std::unique_lock<std::mutex> lock(s->mutex);
  for (;;) {
    s->cv.wait(lock, [&] { return s->posted || s->quit; });
    if (!s->posted) break;
    s->posted = false;
    lock.unlock();
    bool failed = false;
    std::string failure;
    t_crash = &s->crash;
    try {
      perform(*s);
    } catch (abi::__forced_unwind&) {  // thread cancellation must go on unwinding
      t_crash = nullptr;
      throw;
    } catch (...) {
      failed = true;
      failure = describe_current_exception(*s);
    }
    t_crash = nullptr;
    lock.lock();
    if (s->abandoned) --g_abandoned_running;
    s->failed = failed;
    s->failure = std::move(failure);
    s->finished = true;
    s->cv.notify_all();
  }
  lock.unlock();
  stack_t off{};
  off.ss_flags = SS_DISABLE;
  (void)sigaltstack(&off, nullptr);
}

class GuardedController final : public Controller {
 public:
  GuardedController(std::shared_ptr<WorkerState> state, double timeout_s)
      : s_(std::move(state)), timeout_s_(timeout_s), thread_(worker_main, s_) {}

  ~GuardedController() override {
    if (abandoned_) return;
    try {
      if (s_->controller) run(Call::kDestroy, 0, 0.0, false);
    } catch (const std::exception&) {
      // A destructor that throws or is interrupted: the run is over, nothing to tell it.
    }
    if (abandoned_) return;
    {
      const std::lock_guard<std::mutex> lock(s_->mutex);
      s_->quit = true;
    }
    s_->cv.notify_all();
    thread_.join();
  }
  GuardedController(const GuardedController&) = delete;
  GuardedController& operator=(const GuardedController&) = delete;

  // Creates the controller on the worker; throws ControllerFailure when create() throws or makes
  // none.
  void create() {
    run(Call::kCreate, 0, 0.0, false);
    if (!s_->controller)
      throw ControllerFailure(s_->settings->label + ": create() returned no controller (a null pointer)");
  }

  // A failed reset is told at the first step: the Simulation resets its controller while it is
  // being built, before the run's loop that ends a run at a failing tick and writes its outputs.
  void reset(const Observation& first) override {
    refuse_if_abandoned("reset()");
    s_->obs = first;
    try {
      run(Call::kReset, tick_of(first.t), first.t, true);
    } catch (...) {
      deferred_ = std::current_exception();
    }
  }

  Command step(const Observation& obs) override {
    if (deferred_) std::rethrow_exception(std::exchange(deferred_, nullptr));
    refuse_if_abandoned("step()");
    s_->obs = obs;
    run(Call::kStep, tick_of(obs.t), obs.t, true);
    return s_->command;
  }

  double preview_horizon_s() const override { return s_->horizon_s; }
  int preview_samples() const override { return s_->samples; }

 private:
  std::int64_t tick_of(double t) const { return std::llround(t / s_->setup.period_s); }

  // After a call was left running (the module's Simulation.tick may be called again): the
  // worker is not to be touched any more.
  void refuse_if_abandoned(const char* call) const {
    if (abandoned_)
      throw ControllerFailure(s_->settings->label + ": " + call + " cannot run: an earlier call of this controller " +
                              "was left running (past its deadline or interrupted)");
  }

  // Runs one call on the worker and waits for it: up to the deadline when `deadline`, and until
  // the run's stop flag is set.
  void run(Call call, std::int64_t k, double t, bool deadline) {
    const GuardSettings& settings = *s_->settings;
    const std::string at = call == Call::kReset || call == Call::kStep ? " at " + tick_text(k, t) : "";
    {
      const std::string head = "trackbench: " + settings.label + ": ";
      const std::string tail = std::string(" in ") + call_name(call) + at +
                               "; the temporaries are removed and the process ends with that signal\n";
      std::snprintf(s_->crash.head, sizeof s_->crash.head, "%s", head.c_str());
      std::snprintf(s_->crash.tail, sizeof s_->crash.tail, "%s", tail.c_str());
    }
    const std::atomic<bool>* stop = t_stop;
    {
      const std::lock_guard<std::mutex> lock(s_->mutex);
      s_->call = call;
      s_->finished = false;
      s_->posted = true;
    }
    s_->cv.notify_all();

    using Clock = std::chrono::steady_clock;
    const auto started = Clock::now();
    const auto until = started + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout_s_));
    bool late = false, stopped = false;
    const auto wait = [&] {
      std::unique_lock<std::mutex> lock(s_->mutex);
      // The stop flag is set by a signal handler, which cannot notify: it is looked at every 50 ms,
      // from 50 ms on, so that a call that returns at once (a destructor after Ctrl-C) is waited for.
      while (!s_->finished) {
        if (stop && stop->load() && Clock::now() - started >= std::chrono::milliseconds(50)) {
          stopped = true;
          return;
        }
        const auto now = Clock::now();
        if (deadline && now >= until) {
          late = true;
          return;
        }
        auto next = now + std::chrono::milliseconds(50);
        if (deadline && until < next) next = until;
        s_->cv.wait_until(lock, next);
      }
    };
    if (settings.around_wait)
      settings.around_wait(wait);
    else
      wait();
    if (late || stopped) {
      {
        const std::lock_guard<std::mutex> lock(s_->mutex);
        if (!s_->finished) {
          s_->abandoned = true;
          ++g_abandoned_running;
        }
      }
      // The thread cannot be stopped: it keeps the shared state (and the controller) alive and
      // is never joined.
      abandoned_ = true;
      const std::thread::native_handle_type worker = thread_.native_handle();
      thread_.detach();
      ++g_abandoned;
      if (settings.on_abandon) settings.on_abandon(worker);
      if (late)
        throw ControllerTimeout(settings.label + ": " + call_name(call) + " did not return within control.step_timeout_s = " +
                                format_value(timeout_s_) + " s" + at);
      throw ControllerInterrupted(settings.label + ": interrupted in " + call_name(call) + at);
    }
    if (s_->failed) throw ControllerFailure(s_->failure);
  }

  std::shared_ptr<WorkerState> s_;
  double timeout_s_;
  std::thread thread_;
  bool abandoned_ = false;
  std::exception_ptr deferred_;
};

}  // namespace

ControllerEntry guard_controller_entry(ControllerEntry entry, GuardSettings settings) {
  auto shared = std::make_shared<const GuardSettings>(std::move(settings));
  auto create = std::move(entry.create);
  entry.create = [create, shared](const ParamSet& params, const ControllerSetup& setup) -> std::unique_ptr<Controller> {
    install_crash_handlers();
    auto state = std::make_shared<WorkerState>();
    state->create = create;
    state->params = params;
    state->setup = setup;
    state->settings = shared;
    auto guarded = std::make_unique<GuardedController>(state, setup.step_timeout_s);
    guarded->create();
    return guarded;
  };
  return entry;
}

RunStopScope::RunStopScope(const std::atomic<bool>* stop) : previous_(t_stop) { t_stop = stop; }
RunStopScope::~RunStopScope() { t_stop = previous_; }

int abandoned_controller_threads() { return g_abandoned.load(); }
int abandoned_controller_calls_running() { return g_abandoned_running.load(); }

void register_temporary(const std::string& path) {
  if (path.size() >= kTemporaryPathMax) return;
  for (auto& slot : g_temporaries) {
    int expected = 0;
    if (!slot.state.compare_exchange_strong(expected, 1)) continue;
    std::memcpy(slot.path, path.c_str(), path.size() + 1);
    slot.state.store(2, std::memory_order_release);
    return;
  }
}

void unregister_temporary(const std::string& path) {
  for (auto& slot : g_temporaries) {
    int expected = 2;
    if (slot.state.load(std::memory_order_acquire) != 2 || path != slot.path) continue;
    if (!slot.state.compare_exchange_strong(expected, 1)) continue;
    slot.state.store(0, std::memory_order_release);
    return;
  }
}

}  // namespace trackbench
