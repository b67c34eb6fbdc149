#pragma once
// Runs a command-line tool in a shell for CLI tests: exit code and combined output.
#include <array>
#include <cstdio>
#include <string>
#include <sys/wait.h>

namespace springbok::testing {

struct ToolResult {
  int exit_code = -1;
  std::string output;  ///< stdout and stderr together
};

inline ToolResult run_tool(const std::string& command) {
  ToolResult r;
  FILE* p = popen((command + " 2>&1").c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), buf.size(), p)) r.output += buf.data();
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace springbok::testing
