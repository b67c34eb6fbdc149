#pragma once
// Shared by every Springbok command-line tool: one error style, one exit code for
// user errors (2), output files that appear only when complete, plots by matplotlib.
#include <chrono>
#include <fstream>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace springbok::cli {

inline constexpr int kExitUsage = 2;  ///< bad flags, files, config: the user's to fix

/// An error the user caused (a flag, a path, a value); reported in one line, exit 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Runs a tool's body: parses `app`, checks the tagged file flags (output_file), then
/// calls `body`. Help prints and returns 0;
/// a CLI11 parse error, UsageError or ConfigError prints "TOOL: error: ..." and
/// returns 2; any other exception prints and returns 1.
int run(CLI::App& app, int argc, char** argv, const std::function<int()>& body);

/// Refuses (UsageError) an input path that is missing or a directory.
void require_input_file(const std::string& flag, const std::string& path);

/// Tags an option whose value names a file the tool reads (input_file) or writes
/// (output_file); returns `opt` for chaining. run() refuses, after parsing and before
/// the body, an output that is the same file (std::filesystem::equivalent, or equal
/// weakly_canonical paths when one does not exist yet) as another output or as an
/// input (its default counts when the flag is not given), naming both flags.
CLI::Option* input_file(CLI::Option* opt);
CLI::Option* output_file(CLI::Option* opt);

/// A file written to a temporary name beside its target and renamed into place by
/// commit(): a failed run never leaves a partial file that looks complete. An
/// interrupted one (SIGINT, SIGTERM, SIGHUP, unless the tool handles them itself) leaves
/// none at all: a signal handler removes the live temporaries, then the tool dies of the
/// signal as it would have.
class OutputFile {
 public:
  /// Throws UsageError naming `flag` if the directory is missing or unwritable, or
  /// `path` is a directory, or another OutputFile of this process writes the same file.
  OutputFile(const std::string& flag, const std::string& path);
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;
  std::ofstream& stream() { return out_; }
  const std::string& path() const { return path_; }
  /// Path of the not-yet-committed file (for writers that need a name, e.g. plots).
  const std::string& temporary_path() const { return tmp_; }
  /// Flushes and closes the temporary (for a reader of temporary_path(), e.g. a plot
  /// script); throws std::runtime_error naming the flag on a write failure. Idempotent.
  void close();
  /// close()s and renames into place; throws std::runtime_error on I/O failure. A run
  /// with several outputs uses commit_all instead.
  void commit();

 private:
  std::string flag_, path_, tmp_;
  std::string registered_;  ///< the resolved target, in this process's set of live outputs
  std::ofstream out_;
  bool committed_ = false;
  int temporary_slot_ = -1;  ///< where the signal handler finds tmp_ (-1: not tracked)
};

/// Commits a run's outputs together: closes every one first (a write failure, e.g. a
/// full disk, throws before any is renamed), then renames each into place. Not strictly
/// all or nothing: if a later rename fails (rare once every write succeeded: e.g. the
/// target became a directory, or its directory was removed) the earlier outputs are
/// already in place and stay (a replaced file cannot be brought back); the error names
/// the output that failed. Null entries (outputs not asked for) are skipped. Call it
/// once everything the run makes, plots included, has succeeded; anything derived from
/// the committed files (takeoff's table index.cpp) is written after it.
void commit_all(const std::vector<OutputFile*>& outputs);

/// Checks an output path now (before long work) without creating anything.
void require_writable_output(const std::string& flag, const std::string& path);

/// Progress of long work on stderr (stdout keeps the results): "WHAT: DONE/TOTAL UNIT,
/// S s elapsed". report() prints the first and the last report and otherwise at most one
/// line per `kMinInterval` (a 15-jump cyclic run reported 30 lines in 6 s). Silent when
/// `quiet`.
class Progress {
 public:
  static constexpr std::chrono::seconds kMinInterval{1};
  Progress(std::string what, int total, std::string unit, bool quiet);
  void report(int done);

 private:
  std::string what_, unit_;
  int total_;
  bool quiet_, reported_ = false;
  std::chrono::steady_clock::time_point start_, last_line_;
};

/// Runs scripts/NAME with Debian's python3 and matplotlib; `args` are passed as is.
/// On failure throws std::runtime_error in one line naming `plot` (the output, e.g.
/// "--plot out.png"), the script, its exit status and its error (a Python traceback's
/// last line, the exception, whatever came before it; else the first line it printed to
/// stderr).
void run_plot_script(const std::string& name, const std::vector<std::string>& args, const std::string& plot);

}  // namespace springbok::cli
