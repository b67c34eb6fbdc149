#include "springbok/cli/cli.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <map>
#include <set>
#include <csignal>
#include <limits.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "springbok/model/strict_yaml.hpp"

namespace springbok::cli {

namespace {

enum class FileRole { kInput, kOutput };

// The tagged options of this process's one command line (a tool builds one CLI::App).
std::map<const CLI::Option*, FileRole>& file_options() {
  static std::map<const CLI::Option*, FileRole> options;
  return options;
}

// Absolute first: weakly_canonical leaves a relative path relative when none of it
// exists ("F" stays "F" while "./F" becomes "/cwd/F").
std::string resolved(const std::string& path) {
  std::error_code ec;
  const auto p = std::filesystem::weakly_canonical(std::filesystem::absolute(path, ec), ec);
  return ec ? path : p.string();
}

// Same file: equivalent() when both exist (hard and symbolic links too), else the same
// path once `.`, `..` and the existing part's links are resolved.
bool same_file(const std::string& a, const std::string& b) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(a, ec) && fs::exists(b, ec)) {
    const bool eq = fs::equivalent(a, b, ec);
    if (!ec) return eq;
  }
  return resolved(a) == resolved(b);
}

// Refuses an output flag naming the same file as another output or an input of the
// parsed command line: two outputs would race for one file, an input would be replaced.
void check_file_flags(const CLI::App& app) {
  struct Given {
    std::string flag, path;
    FileRole role;
  };
  std::vector<Given> given;
  std::vector<const CLI::App*> apps{&app};
  for (std::size_t i = 0; i < apps.size(); ++i) {
    for (const CLI::Option* opt : apps[i]->get_options()) {
      const auto tag = file_options().find(opt);
      if (tag == file_options().end()) continue;
      const std::string path = opt->count() > 0 ? opt->as<std::string>() : opt->get_default_str();
      if (!path.empty()) given.push_back({opt->get_name(), path, tag->second});
    }
    for (const CLI::App* sub : apps[i]->get_subcommands()) apps.push_back(sub);
  }
  for (std::size_t i = 0; i < given.size(); ++i) {
    if (given[i].role != FileRole::kOutput) continue;
    for (std::size_t j = 0; j < given.size(); ++j) {
      if (j == i || (given[j].role == FileRole::kOutput && j > i) || !same_file(given[i].path, given[j].path)) continue;
      const Given& out = given[i];
      const Given& other = given[j];
      if (other.role == FileRole::kInput)
        throw UsageError(out.flag + ": " + out.path + " is the input " + other.flag + " (" + other.path +
                         "): writing it would replace the input; give another output path");
      throw UsageError(out.flag + ": " + out.path + " is the same file as " + other.flag + " (" + other.path +
                       "): each output needs its own path");
    }
  }
}

// Targets of the OutputFiles alive in this process, resolved: two on one file would
// share one temporary and the later commit would silently replace the earlier one.
std::set<std::string>& live_outputs() {
  static std::set<std::string> targets;
  return targets;
}

// The temporaries of the live OutputFiles, for the signal handler: an interrupted tool
// (SIGINT, SIGTERM, SIGHUP) removes them and dies of the signal, so no *.partial.PID
// file stays behind. Fixed slots of plain chars: the handler may only read memory and
// call unlink(), both async-signal-safe. A slot's path is written before it is marked
// used, and unmarked before it is reused.
constexpr int kTemporarySlots = 64;
struct TemporarySlot {
  char path[PATH_MAX];
  volatile std::sig_atomic_t used;
};
TemporarySlot g_temporaries[kTemporarySlots];
constexpr int kCleanupSignals[] = {SIGINT, SIGTERM, SIGHUP};

extern "C" void remove_temporaries_and_die(int sig) {
  for (TemporarySlot& t : g_temporaries)
    if (t.used) unlink(t.path);
  std::signal(sig, SIG_DFL);
  raise(sig);
}

// Installs the handler for the signals nobody else handles (a tool with its own
// handler, e.g. a server that stops cleanly, keeps it), once per process.
void install_cleanup_handler() {
  static bool installed = false;
  if (installed) return;
  installed = true;
  for (int sig : kCleanupSignals) {
    struct sigaction old{};
    if (sigaction(sig, nullptr, &old) != 0 || old.sa_handler != SIG_DFL) continue;
    struct sigaction sa{};
    sa.sa_handler = remove_temporaries_and_die;
    sigemptyset(&sa.sa_mask);
    for (int other : kCleanupSignals) sigaddset(&sa.sa_mask, other);  // one cleanup at a time
    sigaction(sig, &sa, nullptr);
  }
}

// The slot now holding `path`, or -1 when all are taken (the file is still removed by the
// destructor on an exception; only a signal could then leave it).
int track_temporary(const std::string& path) {
  install_cleanup_handler();
  if (path.size() >= PATH_MAX) return -1;
  for (int i = 0; i < kTemporarySlots; ++i) {
    if (g_temporaries[i].used) continue;
    std::memcpy(g_temporaries[i].path, path.c_str(), path.size() + 1);
    g_temporaries[i].used = 1;
    return i;
  }
  return -1;
}
void untrack_temporary(int slot) {
  if (slot >= 0) g_temporaries[slot].used = 0;
}


}  // namespace

CLI::Option* input_file(CLI::Option* opt) {
  file_options()[opt] = FileRole::kInput;
  return opt;
}

CLI::Option* output_file(CLI::Option* opt) {
  file_options()[opt] = FileRole::kOutput;
  return opt;
}

int run(CLI::App& app, int argc, char** argv, const std::function<int()>& body) {
  const std::string tool = app.get_name();
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << tool << ": error: " << e.what() << " (see " << tool << " --help)\n";
    return kExitUsage;
  }
  try {
    check_file_flags(app);
    return body();
  } catch (const UsageError& e) {
    std::cerr << tool << ": error: " << e.what() << "\n";
    return kExitUsage;
  } catch (const model::ConfigError& e) {
    std::cerr << tool << ": error: " << e.what() << "\n";
    return kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << tool << ": error: " << e.what() << "\n";
    return 1;
  }
}

void require_input_file(const std::string& flag, const std::string& path) {
  struct stat st{};
  if (stat(path.c_str(), &st) != 0) throw UsageError(flag + ": no such file: " + path);
  if (S_ISDIR(st.st_mode)) throw UsageError(flag + ": expected a file, got a directory: " + path);
  if (access(path.c_str(), R_OK) != 0) throw UsageError(flag + ": cannot read " + path);
}

void require_writable_output(const std::string& flag, const std::string& path) {
  if (path.empty()) throw UsageError(flag + ": empty output path");
  struct stat st{};
  if (stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) throw UsageError(flag + ": expected a file path, got a directory: " + path);
  const auto slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
  if (stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) throw UsageError(flag + ": no such directory: " + dir);
  if (access(dir.c_str(), W_OK) != 0) throw UsageError(flag + ": cannot write in directory " + dir);
}

OutputFile::OutputFile(const std::string& flag, const std::string& path) : flag_(flag), path_(path) {
  require_writable_output(flag, path);
  const std::string target = resolved(path);
  if (!live_outputs().insert(target).second)
    throw UsageError(flag + ": " + path + " is already written by another output of this run; each output needs its own path");
  const auto slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "" : path.substr(0, slash + 1);
  const std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
  tmp_ = dir + "." + base + ".partial." + std::to_string(getpid());
  temporary_slot_ = track_temporary(tmp_);  // before the file exists: a signal between removes nothing
  out_.open(tmp_, std::ios::out | std::ios::trunc);
  if (!out_) {
    const int err = errno;
    untrack_temporary(temporary_slot_);
    live_outputs().erase(target);
    throw UsageError(flag + ": cannot create " + tmp_ + ": " + std::strerror(err));
  }
  registered_ = target;
}

OutputFile::~OutputFile() {
  live_outputs().erase(registered_);
  if (!committed_) {
    out_.close();
    std::remove(tmp_.c_str());
  }
  untrack_temporary(temporary_slot_);
}

void OutputFile::close() {
  if (!out_.is_open()) return;
  out_.flush();
  if (!out_) throw std::runtime_error(flag_ + ": write failed for " + path_ + " (nothing written)");
  out_.close();
  if (!out_) throw std::runtime_error(flag_ + ": write failed for " + path_ + " (nothing written)");
}

void OutputFile::commit() {
  close();
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0)
    throw std::runtime_error(flag_ + ": cannot rename into " + path_ + ": " + std::strerror(errno));
  committed_ = true;
  untrack_temporary(temporary_slot_);
}

Progress::Progress(std::string what, int total, std::string unit, bool quiet)
    : what_(std::move(what)), unit_(std::move(unit)), total_(total), quiet_(quiet), start_(std::chrono::steady_clock::now()) {}

void Progress::report(int done) {
  const auto now = std::chrono::steady_clock::now();
  if (quiet_ || (reported_ && done < total_ && now - last_line_ < kMinInterval)) return;
  reported_ = true;
  last_line_ = now;
  const double elapsed_s = std::chrono::duration<double>(now - start_).count();
  char line[64];
  std::snprintf(line, sizeof line, "%.1f", elapsed_s);
  std::cerr << what_ << ": " << done << "/" << total_ << " " << unit_ << ", " << line << " s elapsed" << std::endl;
}

void commit_all(const std::vector<OutputFile*>& outputs) {
  for (OutputFile* f : outputs)
    if (f) f->close();
  for (OutputFile* f : outputs)
    if (f) f->commit();
}

namespace {

// The one line of a failed script's stderr that says what went wrong: with a Python
// traceback anywhere (warnings may come first, e.g. matplotlib building its font cache)
// its last line, the exception; else the first line.
std::string error_line(const std::string& err) {
  std::vector<std::string> lines;
  std::size_t start = 0;
  while (start < err.size()) {
    const std::size_t end = std::min(err.find('\n', start), err.size());
    std::string line = err.substr(start, end - start);
    const auto first = line.find_first_not_of(" \t\r");
    if (first != std::string::npos) lines.push_back(line.substr(first));
    start = end + 1;
  }
  if (lines.empty()) return "no error output";
  const bool traceback =
      std::any_of(lines.begin(), lines.end(), [](const std::string& l) { return l.rfind("Traceback", 0) == 0; });
  return traceback ? lines.back() : lines.front();
}

}  // namespace

void run_plot_script(const std::string& name, const std::vector<std::string>& args, const std::string& plot) {
  const std::string script = std::string(SPRINGBOK_SCRIPTS_DIR) + "/" + name;
  std::vector<std::string> argv_s{SPRINGBOK_PYTHON, script};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& s : argv_s) argv.push_back(s.data());
  argv.push_back(nullptr);
  std::cout.flush();
  int err_pipe[2];
  if (pipe(err_pipe) != 0) throw std::runtime_error(plot + ": cannot start " + script + ": " + std::strerror(errno));
  const pid_t pid = fork();
  if (pid < 0) {
    ::close(err_pipe[0]);
    ::close(err_pipe[1]);
    throw std::runtime_error(plot + ": cannot start " + script);
  }
  if (pid == 0) {
    dup2(err_pipe[1], STDERR_FILENO);
    ::close(err_pipe[0]);
    ::close(err_pipe[1]);
    execv(argv[0], argv.data());
    std::perror(argv[0]);
    _exit(127);
  }
  ::close(err_pipe[1]);
  // The script's stderr is kept, not passed through: a failure is reported in one line.
  std::string err;
  char buf[4096];
  for (ssize_t n; (n = read(err_pipe[0], buf, sizeof buf)) != 0;) {
    if (n < 0) {
      if (errno == EINTR) continue;
      break;
    }
    err.append(buf, static_cast<std::size_t>(n));
  }
  ::close(err_pipe[0]);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw std::runtime_error(plot + ": plot script " + name + " failed (exit status " +
                             std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + "): " + error_line(err) +
                             "; nothing written");
  std::cerr << err;  // warnings of a script that succeeded
}

}  // namespace springbok::cli
