// The step scheduler behind `anima-bake build` (anima/bake/content_build.h): stamps, keys and a
// single-threaded event loop over child processes (posix_spawn + poll on their output pipes).
#include "anima/bake/content_build.h"

#include <fcntl.h>
#include <poll.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>

#include "anima/bake/pack_writer.h"

extern char** environ;

namespace anima::bake {
namespace {

namespace fs = std::filesystem;

constexpr uint64_t kFnvOffset = 0xcbf29ce484222325ull;
constexpr uint64_t kFnvPrime = 0x100000001b3ull;
constexpr size_t kMaxLogBytes = size_t(64) << 10;
constexpr const char* kStampHeader = "anima-bake-stamp 1";

struct Hasher {
  uint64_t h = kFnvOffset;
  void bytes(const void* data, size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < n; ++i) {
      h ^= p[i];
      h *= kFnvPrime;
    }
  }
  void u64(uint64_t v) {
    unsigned char b[8];
    for (int i = 0; i < 8; ++i) b[i] = static_cast<unsigned char>(v >> (8 * i));
    bytes(b, 8);
  }
  // Length-prefixed, so ("ab", "c") and ("a", "bc") hash differently.
  void str(std::string_view s) {
    u64(s.size());
    bytes(s.data(), s.size());
  }
};

std::string hex(uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

struct Stamp {
  uint64_t key = 0;
  uint64_t output = 0;
};

// A stamp that is missing, unreadable or malformed simply means "out of date".
bool read_stamp(const std::string& path, Stamp& stamp) {
  std::ifstream in(path);
  if (!in) return false;
  std::string header, key_word, key_hex, out_word, out_hex;
  if (!std::getline(in, header) || header != kStampHeader) return false;
  if (!(in >> key_word >> key_hex >> out_word >> out_hex)) return false;
  if (key_word != "key" || out_word != "output" || key_hex.size() != 16 || out_hex.size() != 16) {
    return false;
  }
  char* end = nullptr;
  stamp.key = std::strtoull(key_hex.c_str(), &end, 16);
  if (*end != '\0') return false;
  stamp.output = std::strtoull(out_hex.c_str(), &end, 16);
  return *end == '\0';
}

Result<void> write_stamp(const BakeStep& step, const Stamp& stamp) {
  const std::string text = std::string(kStampHeader) + "\nkey " + hex(stamp.key) + "\noutput " +
                           hex(stamp.output) + "\nstep " + step.id + "\n";
  std::vector<std::byte> bytes(text.size());
  std::memcpy(bytes.data(), text.data(), text.size());
  return write_file_atomic(stamp_path(step), bytes);
}

std::string display_path(const std::string& path) {
  std::error_code ec;
  const fs::path cwd = fs::current_path(ec);
  if (ec) return path;
  const fs::path rel = fs::path(path).lexically_proximate(cwd);
  const std::string r = rel.string();
  if (r.empty() || r.rfind("..", 0) == 0) return path;
  return r;
}

std::string seconds_text(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f s", s);
  return buf;
}

void append_bounded(std::string& log, const char* data, size_t n, bool& truncated) {
  if (log.size() >= kMaxLogBytes) {
    truncated = true;
    return;
  }
  const size_t take = std::min(n, kMaxLogBytes - log.size());
  log.append(data, take);
  if (take < n) truncated = true;
}

struct Child {
  size_t step = 0;
  pid_t pid = -1;
  int fds[2] = {-1, -1};  // stdout, stderr read ends
  std::string text[2];
  bool truncated[2] = {false, false};
  std::chrono::steady_clock::time_point start;
  uint64_t key = 0;
};

// Spawns `exe args...` with stdout and stderr on pipes and stdin on /dev/null.
Result<Child> spawn_step(const std::string& exe, const BakeStep& step, size_t index) {
  int out_pipe[2], err_pipe[2];
  if (pipe2(out_pipe, O_CLOEXEC) != 0) return make_error(std::string("pipe: ") + strerror(errno));
  if (pipe2(err_pipe, O_CLOEXEC) != 0) {
    close(out_pipe[0]);
    close(out_pipe[1]);
    return make_error(std::string("pipe: ") + strerror(errno));
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, out_pipe[1], 1);
  posix_spawn_file_actions_adddup2(&actions, err_pipe[1], 2);
  std::vector<std::string> words;
  words.push_back(exe);
  words.insert(words.end(), step.args.begin(), step.args.end());
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  Child child;
  child.step = index;
  child.start = std::chrono::steady_clock::now();
  const int rc = posix_spawn(&child.pid, exe.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(out_pipe[1]);
  close(err_pipe[1]);
  if (rc != 0) {
    close(out_pipe[0]);
    close(err_pipe[0]);
    return make_error("cannot run " + exe + ": " + strerror(rc));
  }
  child.fds[0] = out_pipe[0];
  child.fds[1] = err_pipe[0];
  return child;
}

class Scheduler {
 public:
  Scheduler(const ContentPlan& plan, const BuildOptions& options, uint64_t exe_hash)
      : plan_(plan), options_(options), exe_hash_(exe_hash) {
    report_.steps.resize(plan.steps.size());
    jobs_ = options.jobs > 0 ? options.jobs
                             : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  }

  BuildReport run() {
    const size_t n = plan_.steps.size();
    std::vector<bool> started(n, false);
    for (;;) {
      // Start every ready step while there is room; deciding "up to date" may free more steps.
      bool progress = true;
      while (progress && !failed_ && static_cast<int>(children_.size()) < jobs_) {
        progress = false;
        for (size_t i = 0; i < n && static_cast<int>(children_.size()) < jobs_; ++i) {
          if (started[i] || !ready(i)) continue;
          started[i] = true;
          progress = true;
          start(i);
          if (failed_) break;
        }
      }
      if (children_.empty()) break;
      wait_for_events();
    }
    for (size_t i = 0; i < n; ++i) {
      if (!started[i]) {
        print_error("not run: " + plan_.steps[i].id + " (the build stopped after a failure)");
      }
    }
    return std::move(report_);
  }

 private:
  // Ready once every dependency has finished without failing (a dry run counts "would bake").
  bool ready(size_t i) const {
    for (size_t d : plan_.steps[i].deps) {
      if (!finished_.count(d) || report_.steps[d].state == StepState::kFailed) return false;
    }
    return true;
  }

  void print(const std::string& line) const {
    if (options_.print) options_.print(line);
  }
  void print_error(const std::string& line) const {
    if (options_.print_error) options_.print_error(line);
  }

  std::string counter() {
    // snprintf rather than string concatenation: GCC 12 warns falsely (-Wrestrict) on the latter.
    char buf[48];
    std::snprintf(buf, sizeof buf, "[%zu/%zu] ", ++done_, plan_.steps.size());
    return buf;
  }

  void finish(size_t i, StepState state, double seconds, std::string log) {
    StepOutcome& o = report_.steps[i];
    o.state = state;
    o.seconds = seconds;
    o.log = std::move(log);
    finished_.insert(i);
    const BakeStep& s = plan_.steps[i];
    switch (state) {
      case StepState::kUpToDate:
        print(counter() + s.id + ": up to date");
        break;
      case StepState::kWouldBake:
        print(counter() + s.id + " -> " + display_path(s.output) + ": would bake");
        break;
      case StepState::kBaked:
        print(counter() + s.id + " -> " + display_path(s.output) + " (" + seconds_text(seconds) +
              ")");
        break;
      case StepState::kFailed:
        failed_ = true;
        print_error(counter() + "FAILED " + s.id + " -> " + display_path(s.output) + " (" +
                    seconds_text(seconds) + ")");
        break;
      case StepState::kNotRun:
        break;
    }
    if (!o.log.empty()) {
      std::istringstream lines(o.log);
      for (std::string line; std::getline(lines, line);) {
        if (state == StepState::kFailed) {
          print_error("  " + line);
        } else {
          print("  " + line);
        }
      }
    }
  }

  void start(size_t i) {
    const BakeStep& s = plan_.steps[i];
    bool dep_would_bake = false;
    for (size_t d : s.deps) dep_would_bake |= report_.steps[d].state == StepState::kWouldBake;
    if (dep_would_bake) {
      // Its inputs are not baked yet, so its key cannot be known: it would bake.
      finish(i, StepState::kWouldBake, 0.0, {});
      return;
    }
    auto key = step_key(s, exe_hash_);
    if (!key) {
      finish(i, StepState::kFailed, 0.0, key.error().message);
      return;
    }
    if (!options_.force && up_to_date(s, *key)) {
      finish(i, StepState::kUpToDate, 0.0, {});
      return;
    }
    if (options_.dry_run) {
      finish(i, StepState::kWouldBake, 0.0, {});
      return;
    }
    std::error_code ec;
    fs::remove(stamp_path(s), ec);
    // Subcommands create their output's folder too; doing it here lets any tool be a step.
    fs::create_directories(fs::path(s.output).parent_path(), ec);
    auto child = spawn_step(options_.executable, s, i);
    if (!child) {
      finish(i, StepState::kFailed, 0.0, child.error().message);
      return;
    }
    child->key = *key;
    children_.push_back(std::move(*child));
  }

  bool up_to_date(const BakeStep& s, uint64_t key) const {
    Stamp stamp;
    if (!read_stamp(stamp_path(s), stamp) || stamp.key != key) return false;
    auto out = hash_file(s.output);
    return out.ok() && *out == stamp.output;
  }

  void wait_for_events() {
    std::vector<pollfd> fds;
    std::vector<std::pair<size_t, int>> owner;  // (child index, stream)
    for (size_t c = 0; c < children_.size(); ++c) {
      for (int k = 0; k < 2; ++k) {
        if (children_[c].fds[k] < 0) continue;
        fds.push_back(pollfd{children_[c].fds[k], POLLIN, 0});
        owner.emplace_back(c, k);
      }
    }
    if (!fds.empty()) {
      int rc;
      do {
        rc = poll(fds.data(), fds.size(), -1);
      } while (rc < 0 && errno == EINTR);
      char buf[4096];
      for (size_t f = 0; f < fds.size(); ++f) {
        if (fds[f].revents == 0) continue;
        Child& child = children_[owner[f].first];
        const int k = owner[f].second;
        const ssize_t got = read(child.fds[k], buf, sizeof buf);
        if (got > 0) {
          append_bounded(child.text[k], buf, static_cast<size_t>(got), child.truncated[k]);
        } else if (got == 0 || (errno != EINTR && errno != EAGAIN)) {
          close(child.fds[k]);
          child.fds[k] = -1;
        }
      }
    }
    // Reap children whose pipes are both closed; they have exited or are about to.
    for (size_t c = 0; c < children_.size();) {
      Child& child = children_[c];
      if (child.fds[0] >= 0 || child.fds[1] >= 0) {
        ++c;
        continue;
      }
      int status = 0;
      while (waitpid(child.pid, &status, 0) < 0 && errno == EINTR) {
      }
      reap(child, status);
      children_.erase(children_.begin() + static_cast<std::ptrdiff_t>(c));
    }
  }

  void reap(Child& child, int status) {
    const BakeStep& s = plan_.steps[child.step];
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - child.start).count();
    std::string log = child.text[1].empty() ? std::string() : child.text[1];
    if (child.truncated[1]) log += "\n... (stderr truncated)";
    const bool exited_ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
    if (!exited_ok) {
      if (log.empty()) log = child.text[0];  // a tool that reported on stdout only
      std::string why = WIFEXITED(status) ? "exit status " + std::to_string(WEXITSTATUS(status))
                        : WIFSIGNALED(status)
                            ? "killed by signal " + std::to_string(WTERMSIG(status))
                            : "stopped";
      if (!log.empty() && log.back() != '\n') log += '\n';
      log += why;
      finish(child.step, StepState::kFailed, seconds, log);
      return;
    }
    auto out = hash_file(s.output);
    if (!out) {
      if (!log.empty() && log.back() != '\n') log += '\n';
      log += "exited 0 but did not write " + s.output;
      finish(child.step, StepState::kFailed, seconds, log);
      return;
    }
    auto written = write_stamp(s, Stamp{child.key, *out});
    if (!written) {
      if (!log.empty() && log.back() != '\n') log += '\n';
      log += "cannot write the stamp: " + written.error().message;
      finish(child.step, StepState::kFailed, seconds, log);
      return;
    }
    finish(child.step, StepState::kBaked, seconds, log);
  }

  const ContentPlan& plan_;
  const BuildOptions& options_;
  uint64_t exe_hash_;
  int jobs_ = 1;
  size_t done_ = 0;
  bool failed_ = false;
  std::set<size_t> finished_;
  std::vector<Child> children_;
  BuildReport report_;
};

}  // namespace

int BuildReport::count(StepState s) const {
  int n = 0;
  for (const StepOutcome& o : steps) n += o.state == s;
  return n;
}

std::string BuildReport::summary() const {
  std::string out = std::to_string(count(StepState::kUpToDate)) + " up to date, ";
  if (count(StepState::kWouldBake) > 0) {
    out += std::to_string(count(StepState::kWouldBake)) + " would bake";
  } else {
    out += std::to_string(count(StepState::kBaked)) + " baked";
  }
  if (int f = count(StepState::kFailed)) out += ", " + std::to_string(f) + " failed";
  if (int r = count(StepState::kNotRun)) out += ", " + std::to_string(r) + " not run";
  return out;
}

Result<uint64_t> hash_file(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return make_error(path + ": cannot read: " + std::strerror(errno));
  Hasher h;
  std::vector<unsigned char> buf(size_t(64) << 10);
  size_t got;
  while ((got = std::fread(buf.data(), 1, buf.size(), f)) > 0) h.bytes(buf.data(), got);
  const bool bad = std::ferror(f) != 0;
  std::fclose(f);
  if (bad) return make_error(path + ": read error");
  return h.h;
}

std::string stamp_path(const BakeStep& step) { return step.output + ".stamp"; }

Result<uint64_t> step_key(const BakeStep& step, uint64_t executable_hash) {
  Hasher h;
  h.str("anima-bake step key 1");
  h.u64(executable_hash);
  h.u64(step.args.size());
  for (const std::string& a : step.args) h.str(a);
  h.u64(step.inputs.size());
  for (const std::string& in : step.inputs) {
    auto content = hash_file(in);
    if (!content) return make_error("input " + content.error().message);
    h.str(in);
    h.u64(*content);
  }
  return h.h;
}

std::string current_executable() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : p.string();
}

Result<BuildReport> build_content(const ContentPlan& plan, const BuildOptions& options) {
  if (options.executable.empty()) return make_error("build: no anima-bake executable given");
  auto exe_hash = hash_file(options.executable);
  if (!exe_hash) return make_error("executable " + exe_hash.error().message);
  Scheduler scheduler(plan, options, *exe_hash);
  return scheduler.run();
}

}  // namespace anima::bake
