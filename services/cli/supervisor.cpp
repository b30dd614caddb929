#include "supervisor.hpp"

#include <atomic>
#include <csignal>
#include <fstream>
#include <ostream>
#include <thread>
#include <utility>
#include <variant>

#include "decision_log_format.hpp"
#include "process_group.hpp"

namespace beliefguard::cli {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

constexpr auto kHostsDiscoveryHeadStart = 5s;  // --placement: the others' start before the world's
constexpr auto kMemorySampleEvery = 100ms;     // an unpaced soak runs ~1000 steps a second
constexpr auto kPollEvery = 50ms;

std::atomic<bool> g_interrupted{false};
extern "C" void on_interrupt(int) { g_interrupted.store(true); }

// While it lives, SIGINT and SIGTERM only raise g_interrupted: the wait loop then stops every
// child.
class InterruptGuard {
 public:
  InterruptGuard() {
    g_interrupted.store(false);
    struct sigaction sa {};
    sa.sa_handler = on_interrupt;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
  }
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;
  ~InterruptGuard() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }

 private:
  struct sigaction old_int_ {};
  struct sigaction old_term_ {};
};

// Follows the decision log as the arbiter appends to it: the highest decided step so far.
class DecisionLogTail {
 public:
  explicit DecisionLogTail(fs::path path) : path_(std::move(path)) {}
  std::optional<std::uint64_t> poll() {
    std::ifstream in(path_, std::ios::binary);
    if (!in) return highest_;
    in.seekg(static_cast<std::streamoff>(offset_));
    std::string chunk((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    pending_ += chunk;
    offset_ += chunk.size();
    for (std::size_t nl; (nl = pending_.find('\n')) != std::string::npos;) {
      const std::string line = pending_.substr(0, nl);
      pending_.erase(0, nl + 1);
      try {
        const services::DecisionLogRecord r =
            services::parse_decision_log_line(line, path_.string());
        if (const auto* d = std::get_if<services::LogDecision>(&r))
          highest_ = highest_ ? std::max<std::uint64_t>(*highest_, d->step) : d->step;
      } catch (const services::DecisionLogError&) {
        // Only progress is followed here; the audit after the run names every bad line.
      }
    }
    return highest_;
  }

 private:
  fs::path path_;
  std::size_t offset_ = 0;
  std::string pending_;
  std::optional<std::uint64_t> highest_;
};

// A replica restarted by a fault has caught up once its log, since the restart, says so.
bool caught_up_since(const fs::path& log, std::uintmax_t offset) {
  std::ifstream in(log, std::ios::binary);
  in.seekg(static_cast<std::streamoff>(offset));
  for (std::string line; std::getline(in, line);)
    if (line.find("] info: caught up: ") != std::string::npos) return true;
  return false;
}

// What the launcher knows of a process beyond the OS process itself.
struct FaultState {
  int killed = 0;            // incarnations ended by a `kill` fault
  bool killed_last = false;  // the current incarnation was ended by a fault (not a failure)
  // A belief replica restarted by a fault: where its log stood at the restart, until it logs that
  // it caught up.
  std::optional<std::uintmax_t> catching_up_from;
};

class Supervisor {
 public:
  Supervisor(const SupervisorOptions& options,
             const std::vector<ProcessSpec>& processes,
             const std::vector<FaultSpec>& plan)
      : options_(options),
        specs_(processes),
        plan_(plan),
        state_(processes.size()),
        schedule_(plan, Clock::now()),
        tail_(options.decision_log) {
    for (const ProcessSpec& p : processes) group_.add(p.name, p.argv, log_of(p.name));
  }

  SupervisedRun run(std::ostream& err) {
    SupervisedRun r;
    r.spawn_failed = !launch(err);
    launched_ = last_sample_ = Clock::now();
    schedule_ = FaultSchedule(plan_, launched_);
    while (!r.spawn_failed && !group_.all_exited()) {
      if (g_interrupted.load()) break;
      if (Clock::now() > launched_ + options_.timeout) {
        r.timed_out = true;
        break;
      }
      if (options_.stop_after.count() > 0 && Clock::now() > launched_ + options_.stop_after) {
        r.bounded_stop = true;
        break;
      }
      if (!poll(err)) break;
      std::this_thread::sleep_for(kPollEvery);
      group_.reap();
    }
    r.world_killed = world_killed_for_good();
    r.decided_at_stop = tail_.poll();
    group_.stop();
    r.fired = std::move(fired_);
    r.processes = records();
    return r;
  }

 private:
  fs::path log_of(const std::string& name) const { return options_.out_dir / (name + ".log"); }
  const std::string& world() const { return specs_[0].name; }

  // Across hosts, endpoint discovery between every pair of processes takes longer than on
  // loopback, and the world starts the mission once it has seen every process's status, not every
  // pair matched: there the others start first and discover each other before the world joins.
  bool launch(std::ostream& err) {
    bool started = true;
    for (std::size_t k = 0; k < specs_.size() && started; ++k) {
      const std::size_t i = options_.hosts ? (k + 1) % specs_.size() : k;
      if (specs_[i].deferred) continue;
      if (i == 0 && options_.hosts)
        for (auto until = Clock::now() + kHostsDiscoveryHeadStart;
             Clock::now() < until && !g_interrupted.load();)
          std::this_thread::sleep_for(kPollEvery);
      if (const std::string why = group_.start(specs_[i].name); !why.empty()) {
        err << "beliefguard run: " << why << '\n';
        started = false;
      }
    }
    group_.write_pid_file(options_.out_dir / "pids.txt");
    return started;
  }

  // One turn of the wait loop; false once the mission is over for good.
  bool poll(std::ostream& err) {
    const std::optional<std::uint64_t> decided = tail_.poll();
    if (Clock::now() - last_sample_ >= kMemorySampleEvery) {
      last_sample_ = Clock::now();
      group_.sample_memory(decided.value_or(0));
    }
    const std::vector<std::string> catching_up = replicas_catching_up();
    if (const std::string waits_for = schedule_.held_for(catching_up);
        !waits_for.empty() && held_fault_ != schedule_.fired_count()) {
      held_fault_ = schedule_.fired_count();
      err << "beliefguard run: fault " << plan_[schedule_.fired_count()].text << " held until "
          << waits_for << " has caught up\n";
    }
    // A soak's plan may outlast its mission: nothing more is injected once the mission is over (a
    // replica restarted then has nothing to catch up with and would stop with exit code 1).
    const bool mission_over =
        group_.member(world()).exit.has_value() || (decided && *decided + 1 >= options_.step_limit);
    if (!(options_.soak && mission_over)) inject_due_faults(decided, catching_up, err);
    release_holds(decided, catching_up);
    // Without its world nothing more is decided: the others are stopped now, not after timeouts.
    return !world_killed_for_good() && !world_gone_too_long();
  }

  // The world holds after each step in options_.holds: it goes on once no step fault due by then
  // is left to fire — or when the next one waits for a replica to catch up, which needs steps.
  void release_holds(std::optional<std::uint64_t> decided,
                     const std::vector<std::string>& catching_up) {
    while (released_ < options_.holds.size()) {
      const std::uint64_t hold = options_.holds[released_];
      if (!decided || *decided < hold) return;
      bool pending = false;
      for (std::size_t i = schedule_.fired_count(); i < plan_.size(); ++i)
        pending =
            pending || (plan_[i].trigger == FaultSpec::Trigger::kStep && plan_[i].value <= hold);
      if (pending && schedule_.held_for(catching_up).empty()) return;
      if (!group_.signal(world(), SIGUSR1)) return;  // gone: nothing left to hold
      ++released_;
    }
  }

  bool world_killed_for_good() const {
    if (!state_[0].killed_last || !group_.member(world()).exit) return false;
    for (std::size_t i = schedule_.fired_count(); i < plan_.size(); ++i)
      if (plan_[i].process == world() && plan_[i].action == FaultSpec::Action::kRestart)
        return false;
    return true;
  }

  // Replicas restarted (or started late) by a fault are catching up until their log says so.
  std::vector<std::string> replicas_catching_up() {
    std::vector<std::string> catching_up;
    for (std::size_t i = 0; i < specs_.size(); ++i) {
      std::optional<std::uintmax_t>& from = state_[i].catching_up_from;
      const bool exited = group_.member(specs_[i].name).exit.has_value();
      if (from && !exited && caught_up_since(log_of(specs_[i].name), *from)) from.reset();
      if (from && !exited) catching_up.push_back(specs_[i].name);
    }
    return catching_up;
  }

  void inject_due_faults(std::optional<std::uint64_t> decided,
                         const std::vector<std::string>& catching_up,
                         std::ostream& err) {
    while (const std::optional<FaultSpec> f = schedule_.due(Clock::now(), decided, catching_up)) {
      FiredFault record{
          f->text, decided,
          std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - launched_).count(),
          ""};
      group_.reap();
      record.note = carry_out(*f);
      err << "beliefguard run: fault " << f->text
          << (record.note.empty() ? "" : " not carried out: " + record.note) << " (" << record.ms
          << " ms after launch"
          << (decided ? ", last decided step " + std::to_string(*decided) : std::string()) << ")\n";
      fired_.push_back(std::move(record));
      schedule_.fired(Clock::now());
      group_.write_pid_file(options_.out_dir / "pids.txt");
    }
  }

  // "" or why the fault could not be carried out.
  std::string carry_out(const FaultSpec& f) {
    std::size_t i = 0;
    while (specs_[i].name != f.process) ++i;  // check_fault_plan: every name exists
    FaultState& s = state_[i];
    if (f.action == FaultSpec::Action::kKill) {
      if (!group_.kill(f.process)) return f.process + " had already exited";
      s.killed_last = true;
      ++s.killed;
      return "";
    }
    std::error_code size_ec;
    const std::uintmax_t log_size = fs::file_size(log_of(f.process), size_ec);
    if (std::string why = group_.start(f.process); !why.empty()) return why;
    s.killed_last = false;
    if (is_belief_replica(f.process)) s.catching_up_from = size_ec ? 0 : log_size;
    return "";
  }

  // Once the world has gone, the others must follow soon (they only finish the last step).
  bool world_gone_too_long() {
    if (!group_.member(world()).exit) return false;
    if (!world_exited_) world_exited_ = Clock::now();
    return Clock::now() - *world_exited_ > options_.step_timeout * 2 + 5s;
  }

  std::vector<ProcessRecord> records() const {
    std::vector<ProcessRecord> out;
    for (std::size_t i = 0; i < specs_.size(); ++i) {
      const services::ProcessGroup::Member& m = group_.member(specs_[i].name);
      out.push_back({m.name, m.exit, m.starts, state_[i].killed, specs_[i].deferred,
                     state_[i].killed_last, m.peak_rss_kb,
                     services::longest_memory_growth(m.rss_samples, kHistoryFilledSteps)});
    }
    return out;
  }

  const SupervisorOptions& options_;
  const std::vector<ProcessSpec>& specs_;
  const std::vector<FaultSpec>& plan_;
  services::ProcessGroup group_;
  std::vector<FaultState> state_;  // state_[i] of specs_[i]
  FaultSchedule schedule_;
  DecisionLogTail tail_;
  Clock::time_point launched_, last_sample_;
  std::vector<FiredFault> fired_;
  std::optional<std::size_t> held_fault_;  // the fault whose hold was reported
  std::size_t released_ = 0;               // options_.holds released so far
  std::optional<Clock::time_point> world_exited_;
};

}  // namespace

SupervisedRun supervise(const SupervisorOptions& options,
                        const std::vector<ProcessSpec>& processes,
                        const std::vector<FaultSpec>& plan,
                        std::ostream& err) {
  SupervisedRun r;
  {
    const InterruptGuard guard;
    r = Supervisor(options, processes, plan).run(err);
  }
  r.interrupted = g_interrupted.load();
  return r;
}

}  // namespace beliefguard::cli
