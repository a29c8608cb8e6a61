// The scripted session (scripted_session.hpp).
#include "coop/tools/scripted_session.hpp"

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>

#include <nlohmann/json.hpp>

#include "coop/config.hpp"
#include "coop/control/min_jerk.hpp"
#include "coop/platform/posix/control_socket.hpp"
#include "coop/tools/cli.hpp"

namespace coop::tools::session {

namespace {

constexpr double kDt = config::kControlPeriod_s;
/// coop-sim's settling at the start after the return (experiment.cpp, return_to_start): at least kSettleMin
/// ticks, until within kSettleDistance and below kSettleSpeed, at most kSettleMax ticks; then kLetGo ticks
/// without the hand before the repetition starts.
constexpr int kSettleMinTicks = 200;
constexpr int kSettleMaxTicks = 3000;
constexpr double kSettleDistance_m = 0.002;
constexpr double kSettleSpeed_mps = 0.002;
constexpr int kLetGoTicks = 200;
/// How often the operator asks coop-run for its state, and looks at the person. The control socket is for
/// people and scripts: on this project's 2-core test machine, asking every 5 to 20 ms made the real-time
/// threads of both processes miss their deadlines (the link faulted in most sessions), every 100 ms it did
/// not. The person's flags are read without a system call.
constexpr int kStatusPollMs = 100;
constexpr int kPersonPollMs = 10;
/// coop-sim idles this long with gravity compensation once the transport commands, before the demonstration.
constexpr int kStartupIdleMs = 200;

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

}  // namespace

const char* to_string(PersonTask task) noexcept {
  switch (task) {
    case PersonTask::kIdle: return "idle";
    case PersonTask::kDemonstrate: return "demonstrate";
    case PersonTask::kCarryBack: return "carry back";
    case PersonTask::kGuide: return "guide";
  }
  return "?";
}

// ---------------------------------------------------------------------------------------------- the person

Status Person::configure(const experiment::Scenario& scenario, const hal::sim::SceneParams& scene,
                         double return_duration_s) {
  if (!(return_duration_s > 0)) return Status::kInvalidArgument;
  scenario_ = scenario;
  scene_ = scene;
  return_duration_s_ = return_duration_s;
  return Status::kOk;
}

void Person::request(PersonTask task, std::uint32_t index) noexcept {
  next_task_.store(std::uint8_t(task), std::memory_order_relaxed);
  next_index_.store(index, std::memory_order_relaxed);
  if (task == PersonTask::kDemonstrate || task == PersonTask::kGuide) robot_moving_.store(true, std::memory_order_relaxed);
  if (task == PersonTask::kDemonstrate) demo_finished_.store(false, std::memory_order_relaxed);
  if (task == PersonTask::kCarryBack) carried_back_.store(false, std::memory_order_relaxed);
  requested_.fetch_add(1, std::memory_order_release);
}

void Person::fail(const char* why) noexcept {
  error_.store(why, std::memory_order_release);
  task_ = PersonTask::kIdle;
}

void Person::end_phase(const hal::sim::PlantState& s) noexcept {
  if (task_ != PersonTask::kDemonstrate && task_ != PersonTask::kGuide) return;
  coworker_.end_repetition();
  current_.duration_s = t_phase_s_;
  const Vec3 hole = experiment::hole_position_b(s, scene_);
  const Vec3& rod = scene_.rod.base_b;
  current_.final_error_m = std::hypot(hole.x() - rod.x(), hole.y() - rod.y());
  const std::size_t n = published_.load(std::memory_order_relaxed);
  if (n < kMaxPhases) {
    results_[n] = current_;
    published_.store(n + 1, std::memory_order_release);
  }
}

void Person::begin(PersonTask task, std::uint32_t index, const hal::sim::PlantState& s) noexcept {
  end_phase(s);
  task_ = task;
  index_ = index;
  t_phase_s_ = 0;
  demonstration_end_.reset();
  current_ = PersonPhaseResult{};
  current_.task = task;
  current_.index = index;
  switch (task) {
    case PersonTask::kIdle: break;
    case PersonTask::kDemonstrate:
      if (!coworker_ready_) {  // the person's path starts where the hole is now (coop-sim: after the start-up)
        if (!ok(coworker_.configure(experiment::coworker_config(scenario_, scene_, experiment::hole_position_b(s, scene_))))) {
          fail("the co-worker refused the scenario's configuration");
          return;
        }
        coworker_ready_ = true;
      }
      p_start_b_ = s.plate_b.p;
      if (!ok(coworker_.start_demonstration(s.plate_b.R))) fail("the co-worker refused the demonstration");
      break;
    case PersonTask::kCarryBack:
      if (!coworker_ready_) {
        fail("carry back before a demonstration: the person does not know where the task starts");
        return;
      }
      p_carry_from_b_ = s.plate_b.p;
      settle_ticks_ = -1;
      let_go_ticks_ = -1;
      break;
    case PersonTask::kGuide:
      if (!coworker_ready_ || !ok(coworker_.start_repetition(index, s.plate_b.R))) fail("the co-worker refused the repetition");
      break;
  }
}

void Person::step(hal::sim::Plant& plant) noexcept {
  const hal::sim::PlantState& s = plant.state();
  const std::uint32_t requested = requested_.load(std::memory_order_acquire);
  if (requested != taken_.load(std::memory_order_relaxed)) {
    begin(PersonTask(next_task_.load(std::memory_order_relaxed)), next_index_.load(std::memory_order_relaxed), s);
    taken_.store(requested, std::memory_order_release);
  }
  hal::sim::PlateForce force;
  switch (task_) {
    case PersonTask::kIdle: break;
    case PersonTask::kDemonstrate:
    case PersonTask::kGuide: {
      if (!ok(coworker_.step(kDt, s.plate_b, s.plate_v_b, s.plate_omega_b, out_))) {
        fail("the co-worker's step failed");
        break;
      }
      force.force_b = out_.force_b;
      force.point_plate = out_.point_plate;
      t_phase_s_ += kDt;
      if (robot_moving_.load(std::memory_order_acquire)) {
        const double f = out_.force_b.norm();
        current_.human_effort_Ns += f * kDt;
        if (f > current_.human_peak_force_N) current_.human_peak_force_N = f;
      }
      if (task_ == PersonTask::kDemonstrate) {
        if (demonstration_end_.step(out_.finished, s.plate_v_b.norm(), kDt)) {  // coop-sim's rule
          demo_finished_.store(true, std::memory_order_release);
        }
      }
      break;
    }
    case PersonTask::kCarryBack: {
      // the hand follows the robot's return (a minimum-jerk move to the start over the return's duration) with
      // the guiding hand's spring, damper and force limit, and keeps pushing at the start until the plate rests
      // there (coop-sim's return_to_start); then it lets go
      if (let_go_ticks_ >= 0) {
        if (++let_go_ticks_ >= kLetGoTicks) carried_back_.store(true, std::memory_order_release);
        break;
      }
      t_phase_s_ += kDt;
      const MinJerkProfile m = min_jerk_profile(t_phase_s_, return_duration_s_);
      const Vec3 d = p_start_b_ - p_carry_from_b_;
      const Vec3 p_ref = p_carry_from_b_ + m.s * d;
      const Vec3 v_ref = m.ds * d;
      Vec3 F = scenario_.coworker_stiffness_Npm * (p_ref - s.plate_b.p) + scenario_.coworker_damping_Nspm * (v_ref - s.plate_v_b);
      if (F.norm() > scenario_.coworker_max_force_N) F *= scenario_.coworker_max_force_N / F.norm();
      force.force_b = F;  // at the plate centre
      if (t_phase_s_ >= return_duration_s_) {
        ++settle_ticks_;
        const bool there = (s.plate_b.p - p_start_b_).norm() < kSettleDistance_m && s.plate_v_b.norm() < kSettleSpeed_mps;
        if ((settle_ticks_ >= kSettleMinTicks && there) || settle_ticks_ >= kSettleMaxTicks) let_go_ticks_ = 0;
      }
      break;
    }
  }
  (void)plant.set_plate_force(force);
}

void Person::hook(void* user, hal::sim::Plant& plant, std::uint64_t) noexcept { static_cast<Person*>(user)->step(plant); }

// ------------------------------------------------------------------------------------------------ the script

bool parse_session(const std::string& text, std::vector<SessionStep>& steps, std::string& why) {
  std::vector<SessionStep> out;
  std::size_t begin = 0;
  while (begin <= text.size()) {
    const std::size_t comma = text.find(',', begin);
    const std::string item = text.substr(begin, comma == std::string::npos ? std::string::npos : comma - begin);
    begin = comma == std::string::npos ? text.size() + 1 : comma + 1;
    SessionStep s;
    const std::size_t colon = item.find(':');
    s.verb = item.substr(0, colon);
    if (s.verb == "repeat") {
      std::uint64_t n = 1;
      if (colon != std::string::npos && !cli::parse_unsigned(item.substr(colon + 1).c_str(), 1, 100, n)) {
        why = "'" + item + "': repeat takes a count 1..100 (repeat:N)";
        return false;
      }
      s.count = int(n);
    } else if (s.verb != "demonstrate" && s.verb != "save" && s.verb != "quit" && s.verb != "status") {
      why = "'" + item + "' is not a step (demonstrate, repeat[:N], save, status, quit)";
      return false;
    } else if (colon != std::string::npos) {
      why = "'" + item + "': only repeat takes a count";
      return false;
    }
    out.push_back(s);
  }
  if (out.empty()) {
    why = "no steps";
    return false;
  }
  steps = std::move(out);
  return true;
}

bool load_scenario_file(const std::string& path, experiment::Scenario& scenario, std::string& why) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  const nlohmann::json j = nlohmann::json::parse(text.str(), nullptr, false);
  if (!in || j.is_discarded()) {
    why = path + ": cannot read it as JSON";
    return false;
  }
  if (!experiment::scenario_from_json(j, scenario, why)) {
    why = path + ": " + why;
    return false;
  }
  return true;
}

// ---------------------------------------------------------------------------------------------- the operator

struct Operator::ClientHolder {
  posix::ControlClient client;
};

Operator::Operator(Person& person, const experiment::Scenario& scenario, std::string socket_path,
                   std::vector<SessionStep> steps)
    : person_(person), scenario_(scenario), socket_path_(std::move(socket_path)), steps_(std::move(steps)),
      client_(new ClientHolder) {}

Operator::~Operator() {
  if (thread_.joinable()) thread_.join();
  delete client_;
}

void Operator::start() { thread_ = std::thread([this] { run(); }); }

void Operator::say(const std::string& line) {
  log_.push_back(line);
  std::printf("session: %s\n", line.c_str());
  std::fflush(stdout);
}

bool Operator::connect(int timeout_ms) {
  std::string why;
  for (int waited = 0; waited <= timeout_ms; waited += 50) {
    if (client_->client.connect(socket_path_, why)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  error_ = "no coop-run at " + socket_path_ + " within " + std::to_string(timeout_ms / 1000) + " s: " + why;
  return false;
}

bool status_repetition(const std::string& answer, std::uint32_t& repetition) {
  static const std::string kKey = ", repetition ";
  const std::size_t at = answer.find(kKey);
  if (answer.rfind("ok status: ", 0) != 0 || at == std::string::npos) return false;
  const char* first = answer.c_str() + at + kKey.size();
  if (*first < '0' || *first > '9') return false;
  char* end = nullptr;
  errno = 0;
  const unsigned long n = std::strtoul(first, &end, 10);
  if (end == first || errno != 0 || n > 0xffffffffUL || (*end != ',' && *end != '\0')) return false;
  repetition = static_cast<std::uint32_t>(n);
  return true;
}

bool Operator::ask(const std::string& command, std::string& answer, int timeout_ms) {
  std::string why;
  if (!client_->client.connected() && !connect(60000)) return false;
  if (!client_->client.ask(command, answer, timeout_ms, why)) {
    error_ = "'" + command + "': " + why;
    return false;
  }
  return true;
}

bool Operator::command(const char* word) {
  std::string answer;
  if (!ask(word, answer)) return false;
  if (answer != std::string("ok ") + word) {
    error_ = std::string(word) + ": " + answer;
    return false;
  }
  return true;
}

bool Operator::status(std::string& answer) {
  if (!ask("status", answer)) return false;
  if (answer.rfind("ok status: faulted", 0) == 0) {
    error_ = "coop-run faulted: " + answer;
    return false;
  }
  return true;
}

/// Wait until coop-run's state is `state` (leave = false) or is no longer `state` (leave = true).
bool Operator::wait_state(const char* state, double timeout_s, bool leave) {
  const std::string prefix = std::string("ok status: ") + state + ",";
  const auto t0 = Clock::now();
  std::string answer;
  while (seconds_since(t0) < timeout_s) {
    if (!status(answer)) return false;
    if ((answer.rfind(prefix, 0) == 0) != leave) return true;
    if (const char* e = person_.error(); *e) {
      error_ = std::string("the person: ") + e;
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(kStatusPollMs));
  }
  error_ = std::string("coop-run did not ") + (leave ? "leave " : "reach ") + state + " within " +
           std::to_string(int(timeout_s)) + " s (last: " + answer + ")";
  return false;
}

bool Operator::wait_person(bool (Person::*flag)() const noexcept, double timeout_s, const char* what) {
  const auto t0 = Clock::now();
  auto last_status = t0;
  std::string answer;
  while (seconds_since(t0) < timeout_s) {
    if ((person_.*flag)()) return true;
    if (const char* e = person_.error(); *e) {
      error_ = std::string("the person: ") + e;
      return false;
    }
    if (Clock::now() - last_status >= std::chrono::milliseconds(kStatusPollMs)) {  // a fault ends the wait
      last_status = Clock::now();
      if (!status(answer)) return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(kPersonPollMs));
  }
  error_ = std::string("the person did not ") + what + " within " + std::to_string(int(timeout_s)) + " s";
  return false;
}

bool Operator::let_go() {
  person_.request(PersonTask::kIdle);
  const auto t0 = Clock::now();
  while (person_.requests_taken() != person_.requests_made()) {
    if (seconds_since(t0) >= 5.0) {
      error_ = "the plant's loop did not take the person's letting go within 5 s";
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(kPersonPollMs));
  }
  return true;
}

/// Wait until both arms take coop-run's torque, then the start-up's idle (coop-sim: 200 ticks).
bool Operator::wait_commanding(double timeout_s) {
  const auto t0 = Clock::now();
  std::string answer;
  while (seconds_since(t0) < timeout_s) {
    if (!ask("status", answer)) return false;
    if (answer.find("arms commanding/commanding") != std::string::npos) {
      std::this_thread::sleep_for(std::chrono::milliseconds(kStartupIdleMs));
      return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(kStatusPollMs));
  }
  error_ = "coop-run's arms were not commanding within " + std::to_string(int(timeout_s)) + " s (last: " + answer + ")";
  return false;
}

bool Operator::demonstrate() {
  if (!wait_commanding(30.0)) return false;
  if (!command("demonstrate")) return false;
  person_.request(PersonTask::kDemonstrate);
  say("demonstration started");
  if (!wait_person(&Person::demonstration_finished, scenario_.max_repetition_s, "finish the demonstration")) return false;
  if (!command("stop")) return false;
  // the person holds the plate while the learning thread encodes (coop-sim: the co-worker steps on); coop-run's
  // status may still say demonstrating just after the answer
  if (!wait_state("demonstrating", 2.0, true)) return false;
  if (!wait_state("ready", 30.0, false)) return false;
  person_.robot_stopped();
  if (!let_go()) return false;
  say("demonstration encoded");
  return true;
}

bool Operator::repetition() {
  if (!wait_commanding(30.0)) return false;
  if (!command("return")) return false;
  person_.request(PersonTask::kCarryBack);
  if (!wait_person(&Person::carried_back, person_.return_duration_s() + 10.0, "carry the plate back")) return false;
  if (!wait_state("ready", 5.0, false)) return false;  // the robot's return has ended too
  std::string answer;
  std::uint32_t before = 0;
  if (!status(answer)) return false;
  if (!status_repetition(answer, before)) {
    error_ = "coop-run's status has no repetition: " + answer;
    return false;
  }
  if (!command("repeat")) return false;
  const std::uint32_t index = next_repetition_++;
  person_.request(PersonTask::kGuide, index);
  // coop-run's status is its console's last tick record: it may still say ready just after the answer
  if (!wait_state("ready", 2.0, true)) return false;
  if (!wait_state("ready", scenario_.max_repetition_s, false)) return false;
  // Ready again is not yet a learned repetition: the controller also stops a repetition when an arm no longer
  // applies its torque (a KRC that fell back to monitor mode), and faults a few cycles later. The repetition is
  // done when the counter moved on; a fault within the next second is the link's, anything else is an error.
  std::uint32_t after = before;
  const auto t_ready = Clock::now();
  while (true) {
    if (!status(answer)) return false;  // faulted: error() says so
    if (status_repetition(answer, after) && after > before) break;
    if (seconds_since(t_ready) >= 1.0) {
      error_ = "coop-run ended repetition " + std::to_string(before) + " without learning it (last: " + answer + ")";
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(kStatusPollMs));
  }
  person_.robot_stopped();
  // the person keeps guiding for the dwell, then lets go (coop-sim: dwell_s after the controller is ready)
  std::this_thread::sleep_for(std::chrono::duration<double>(scenario_.dwell_s));
  if (!let_go()) return false;
  say("repetition " + std::to_string(index) + " done");
  return true;
}

bool Operator::step(const SessionStep& s) {
  std::string answer;
  if (s.verb == "demonstrate") return demonstrate();
  if (s.verb == "repeat") {
    for (int i = 0; i < s.count; ++i)
      if (!repetition()) return false;
    return true;
  }
  if (s.verb == "save") {
    if (!ask("save", answer)) return false;
    say(answer);
    if (answer.rfind("ok save", 0) != 0) {
      error_ = "save: " + answer;
      return false;
    }
    return true;
  }
  if (s.verb == "status") {
    if (!ask("status", answer)) return false;
    say(answer);
    return true;
  }
  // quit: coop-run stops under control and exits; a later step waits for the next coop-run
  if (!ask("quit", answer)) return false;
  say(answer);
  client_->client.close();
  // the old socket file goes when coop-run has stopped: wait for that before connecting again
  for (int i = 0; i < 200 && std::filesystem::exists(socket_path_); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  return answer == "ok quit";
}

void Operator::run() {
  succeeded_ = true;
  for (const SessionStep& s : steps_) {
    if (!step(s)) {
      succeeded_ = false;
      say("FAILED at '" + s.verb + "': " + error_);
      break;
    }
  }
  if (succeeded_) say("every step done");
  finished_.store(true, std::memory_order_release);
}

std::string Operator::report_json() const {
  nlohmann::json phases = nlohmann::json::array();
  for (std::size_t i = 0; i < person_.phases(); ++i) {
    const PersonPhaseResult& p = person_.phase(i);
    phases.push_back({{"task", to_string(p.task)},
                      {"index", p.index},
                      {"duration_s", p.duration_s},
                      {"final_error_m", p.final_error_m},
                      {"human_effort_Ns", p.human_effort_Ns},
                      {"human_peak_force_N", p.human_peak_force_N}});
  }
  nlohmann::json j = {{"succeeded", succeeded_}, {"error", error_}, {"log", log_}, {"phases", phases}};
  return j.dump(2) + "\n";
}

bool Operator::write_report(const std::string& path) const {
  std::ofstream out(path);
  out << report_json();
  return bool(out);
}

// ------------------------------------------------------------------------------------- in a simulator's main

bool SimulatorSession::load(const char* scenario_path, const char* steps, const char* socket_path,
                            const char* report_path, std::string& why) {
  if (!load_scenario_file(scenario_path, scenario_, why) || !parse_session(steps, steps_, why)) return false;
  socket_path_ = socket_path;
  report_path_ = report_path != nullptr ? report_path : "";
  return true;
}

Status SimulatorSession::start(const hal::sim::SceneParams& scene) {
  person_.reset(new Person);
  const Status s = person_->configure(scenario_, scene, experiment::controller_params(scenario_).return_duration_s);
  if (!ok(s)) return s;
  operator_.reset(new Operator(*person_, scenario_, socket_path_, steps_));
  operator_->start();
  return Status::kOk;
}

int SimulatorSession::finish(const char* program) {
  if (!operator_) return 0;
  if (!operator_->finished()) std::printf("%s: the session did not end within --seconds\n", program);
  if (!report_path_.empty() && !operator_->write_report(report_path_))
    std::fprintf(stderr, "%s: cannot write %s\n", program, report_path_.c_str());
  const bool good = operator_->finished() && operator_->succeeded();
  operator_.reset();  // joins the operator's thread (it has ended, or ends at its next timeout)
  return good ? 0 : 3;
}

}  // namespace coop::tools::session
