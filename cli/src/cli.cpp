#include "springbok/cli/cli.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "springbok/model/strict_yaml.hpp"

namespace springbok::cli {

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
  const auto slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "" : path.substr(0, slash + 1);
  const std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
  tmp_ = dir + "." + base + ".partial." + std::to_string(getpid());
  out_.open(tmp_, std::ios::out | std::ios::trunc);
  if (!out_) throw UsageError(flag + ": cannot create " + tmp_ + ": " + std::strerror(errno));
}

OutputFile::~OutputFile() {
  if (!committed_) {
    out_.close();
    std::remove(tmp_.c_str());
  }
}

void OutputFile::commit() {
  out_.flush();
  if (!out_) throw std::runtime_error(flag_ + ": write failed for " + path_);
  out_.close();
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0)
    throw std::runtime_error(flag_ + ": cannot rename into " + path_ + ": " + std::strerror(errno));
  committed_ = true;
}

void run_plot_script(const std::string& name, const std::vector<std::string>& args) {
  const std::string script = std::string(SPRINGBOK_SCRIPTS_DIR) + "/" + name;
  std::vector<std::string> argv_s{SPRINGBOK_PYTHON, script};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& s : argv_s) argv.push_back(s.data());
  argv.push_back(nullptr);
  std::cout.flush();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("cannot start " + script);
  if (pid == 0) {
    execv(argv[0], argv.data());
    std::perror(argv[0]);
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw std::runtime_error("plot script " + script + " failed (exit status " +
                             std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ")");
}

}  // namespace springbok::cli
