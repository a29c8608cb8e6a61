// A scripted session for coop-run's end-to-end runs (docs/deployment-config.md, "Scripted sessions"): the
// person beside the robot and the operator at the console, inside a process that simulates the robot (the
// emulated KRC of tools/fri-robot-sim), built from the same scenario file as coop-sim's in-process run.
//
//  - Person: the simulated co-worker of coop-sim (hal/sim CoWorker) on the simulator's plant. It runs in the
//    plant-step hook, before every plant step: it reads the plate's state and sets the person's force on the
//    plate. What it does (demonstrate, carry the plate back, guide a repetition, nothing) the operator tells it,
//    as an operator tells a person beside a real robot. Bounded work per step, no allocation.
//  - Operator: a thread that runs the session's steps through coop-run's control socket (demonstrate, repeat,
//    save, quit, and waiting for the next coop-run after a quit), in coop-sim's order: the person starts a
//    phase when coop-run has answered its command, the operator ends the demonstration when the person has
//    finished and the plate rests, and ends a repetition the dwell after the controller is ready again.
//
// The session's report (the person's measurements: the hole to the rod after each repetition, the effort) is
// what coop-run cannot know; coop-run's own logs carry the rest. Host tool code: the operator may allocate.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "coop/hal/sim/coworker.hpp"
#include "coop/hal/sim/plant.hpp"
#include "coop/hal/sim/scene.hpp"
#include "coop/status.hpp"
#include "experiment.hpp"

namespace coop::tools::session {

/// What the person is doing.
enum class PersonTask : std::uint8_t {
  kIdle = 0,     ///< hands off the plate
  kDemonstrate,  ///< the kinesthetic demonstration (slow, no deviation)
  kCarryBack,    ///< carry the plate back to where the demonstration started, with the robot's return
  kGuide,        ///< guide cooperative repetition `index`
};
[[nodiscard]] const char* to_string(PersonTask task) noexcept;

/// The person's measurements of one phase (demonstration or repetition), published when it ends.
struct PersonPhaseResult {
  PersonTask task = PersonTask::kIdle;
  std::uint32_t index = 0;            ///< repetition index (coop-sim's: 1, 2, ...), 0 for the demonstration
  double duration_s = 0;              ///< from the start to the end of the phase (the operator's end)
  double final_error_m = 0;           ///< the hole to the rod's axis (horizontal) at the end
  double human_effort_Ns = 0;         ///< integral of |F_h| while the robot moved (the operator says until when)
  double human_peak_force_N = 0;
};

/// The person (file comment). One simulator thread calls step(); request() and the queries are for the
/// operator thread.
class Person {
 public:
  static constexpr std::size_t kMaxPhases = 64;

  /// The scenario, the scene the plant was built from and the controller's return duration (the robot's
  /// return that the person goes along with).
  [[nodiscard]] Status configure(const experiment::Scenario& scenario, const hal::sim::SceneParams& scene,
                                 double return_duration_s);

  [[nodiscard]] double return_duration_s() const noexcept { return return_duration_s_; }
  /// Operator thread: do `task` from the next step (index: the repetition for kGuide).
  void request(PersonTask task, std::uint32_t index = 0) noexcept;
  /// Operator thread: the robot stopped moving (the controller is ready): the effort of the phase ends here.
  void robot_stopped() noexcept { robot_moving_.store(false, std::memory_order_release); }
  /// The demonstration's intention has arrived and the plate has rested 0.5 s (coop-sim's end of it).
  [[nodiscard]] bool demonstration_finished() const noexcept { return demo_finished_.load(std::memory_order_acquire); }
  /// The carried plate is back at the start and at rest, and the person has let go (0.2 s ago).
  [[nodiscard]] bool carried_back() const noexcept { return carried_back_.load(std::memory_order_acquire); }
  /// Requests taken by step() so far (request() increments the target).
  [[nodiscard]] std::uint32_t requests_taken() const noexcept { return taken_.load(std::memory_order_acquire); }
  /// Requests made so far: every one is taken once requests_taken() equals it.
  [[nodiscard]] std::uint32_t requests_made() const noexcept { return requested_.load(std::memory_order_acquire); }
  [[nodiscard]] std::size_t phases() const noexcept { return published_.load(std::memory_order_acquire); }
  [[nodiscard]] const PersonPhaseResult& phase(std::size_t i) const noexcept { return results_[i]; }
  /// A step that failed (the co-worker refused a configuration or a state), as text; empty when none.
  [[nodiscard]] const char* error() const noexcept { return error_.load(std::memory_order_acquire); }

  /// Simulator thread, before each plant step: the person's force for this step.
  void step(hal::sim::Plant& plant) noexcept;
  /// The plant-step hook's form (user: the Person).
  static void hook(void* user, hal::sim::Plant& plant, std::uint64_t cycle) noexcept;

 private:
  void begin(PersonTask task, std::uint32_t index, const hal::sim::PlantState& s) noexcept;
  void end_phase(const hal::sim::PlantState& s) noexcept;
  void fail(const char* why) noexcept;

  experiment::Scenario scenario_;
  hal::sim::SceneParams scene_;
  double return_duration_s_ = 3.0;
  hal::sim::CoWorker coworker_;
  hal::sim::CoWorkerOutput out_;
  bool coworker_ready_ = false;
  Vec3 p_start_b_ = Vec3::Zero();  ///< the plate frame's origin when the demonstration started

  // requests (operator -> step)
  std::atomic<std::uint32_t> requested_{0};
  std::atomic<std::uint32_t> taken_{0};
  std::atomic<std::uint8_t> next_task_{0};
  std::atomic<std::uint32_t> next_index_{0};
  std::atomic<bool> robot_moving_{false};
  // state of the step thread
  PersonTask task_ = PersonTask::kIdle;
  std::uint32_t index_ = 0;
  double t_phase_s_ = 0;
  experiment::DemonstrationEnd demonstration_end_;
  Vec3 p_carry_from_b_ = Vec3::Zero();
  int settle_ticks_ = -1;  ///< carry back: ticks since the return's reference arrived; -1 before
  int let_go_ticks_ = -1;  ///< carry back: ticks since the person let go; -1 before
  PersonPhaseResult current_;
  // results (step -> operator)
  std::atomic<bool> demo_finished_{false};
  std::atomic<bool> carried_back_{false};
  PersonPhaseResult results_[kMaxPhases];
  std::atomic<std::size_t> published_{0};
  std::atomic<const char*> error_{""};
};

/// One step of a session script ("demonstrate", "repeat:N", "save", "quit", "status").
struct SessionStep {
  std::string verb;
  int count = 1;
};

/// Parse "demonstrate,repeat:2,save,quit,repeat:1,quit": steps separated by commas; repeat takes a count
/// 1..100. After a quit the next step waits for the next coop-run's control socket. false with the reason.
[[nodiscard]] bool parse_session(const std::string& text, std::vector<SessionStep>& steps, std::string& why);

/// The repetition counter of a coop-run status answer ("ok status: ready, repetition 3, ..."): the repetition
/// the controller runs or runs next, one more than the repetitions it has learned. false when the answer has none.
[[nodiscard]] bool status_repetition(const std::string& answer, std::uint32_t& repetition);

/// Read a coop-sim scenario file (JSON, experiment::scenario_from_json). false with the reason.
[[nodiscard]] bool load_scenario_file(const std::string& path, experiment::Scenario& scenario, std::string& why);

/// The operator (file comment): runs the steps in a thread against the control socket at `socket_path`.
class Operator {
 public:
  Operator(Person& person, const experiment::Scenario& scenario, std::string socket_path,
           std::vector<SessionStep> steps);
  ~Operator();
  Operator(const Operator&) = delete;
  Operator& operator=(const Operator&) = delete;

  void start();
  [[nodiscard]] bool finished() const noexcept { return finished_.load(std::memory_order_acquire); }
  /// After finished(): true when every step succeeded; else error() says which and why.
  [[nodiscard]] bool succeeded() const noexcept { return succeeded_; }
  [[nodiscard]] const std::string& error() const noexcept { return error_; }
  /// The session's report (JSON text): the steps with their answers and the person's phases.
  [[nodiscard]] std::string report_json() const;
  /// Write report_json() to `path`; false when it could not be written.
  [[nodiscard]] bool write_report(const std::string& path) const;

 private:
  void run();
  bool step(const SessionStep& s);
  bool ask(const std::string& command, std::string& answer, int timeout_ms = 5000);
  /// Send `word` and require coop-run's "ok word"; else error() says what it answered.
  bool command(const char* word);
  /// Ask coop-run's status; a faulted controller is an error.
  bool status(std::string& answer);
  bool connect(int timeout_ms);
  bool wait_state(const char* state, double timeout_s, bool leave);
  bool wait_commanding(double timeout_s);
  bool demonstrate();
  bool repetition();
  bool wait_person(bool (Person::*flag)() const noexcept, double timeout_s, const char* what);
  /// The person lets go (kIdle) and the plant's loop has taken it, so the phase is in the report before coop-run
  /// stops stepping the plant.
  bool let_go();
  void say(const std::string& line);

  Person& person_;
  experiment::Scenario scenario_;
  std::string socket_path_;
  std::vector<SessionStep> steps_;
  std::thread thread_;
  std::atomic<bool> finished_{false};
  bool succeeded_ = false;
  std::string error_;
  std::uint32_t next_repetition_ = 1;
  std::vector<std::string> log_;
  struct ClientHolder;
  ClientHolder* client_ = nullptr;
};

/// A simulator's session from its command line (--scenario, --session, --control-socket, --session-report):
/// the scenario and steps, then the person on the simulator's plant and the operator's thread, then the report.
class SimulatorSession {
 public:
  /// Read the scenario file and parse the steps; false with the reason. report_path may be null.
  [[nodiscard]] bool load(const char* scenario_path, const char* steps, const char* socket_path,
                          const char* report_path, std::string& why);
  [[nodiscard]] const experiment::Scenario& scenario() const noexcept { return scenario_; }
  /// The person on the plant built from `scene`, and the operator's thread started. Call it before the
  /// simulator's thread asks for SCHED_FIFO: the operator is no real-time thread. Then install hook() with user()
  /// as the plant-step hook.
  [[nodiscard]] Status start(const hal::sim::SceneParams& scene);
  static void hook(void* user, hal::sim::Plant& plant, std::uint64_t cycle) noexcept { Person::hook(user, plant, cycle); }
  [[nodiscard]] void* user() noexcept { return person_.get(); }
  [[nodiscard]] bool finished() const noexcept { return operator_ && operator_->finished(); }
  /// End it: the report written, the operator's thread joined. 0 when every step succeeded, 3 when one failed or
  /// the session did not end (said on standard output, prefixed with `program`).
  [[nodiscard]] int finish(const char* program);

 private:
  experiment::Scenario scenario_;
  std::vector<SessionStep> steps_;
  std::string socket_path_, report_path_;
  std::unique_ptr<Person> person_;
  std::unique_ptr<Operator> operator_;
};

}  // namespace coop::tools::session
