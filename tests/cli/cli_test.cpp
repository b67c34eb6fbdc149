// springbok::cli: an output flag naming the same file as another output or an input is
// refused before the tool's body runs (exit 2, both flags named); two OutputFiles of
// one run never share a target; a failed plot script is reported by its exception;
// progress lines are throttled.
#include <algorithm>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <csignal>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "springbok/cli/cli.hpp"

namespace springbok::cli {
namespace {

namespace fs = std::filesystem;

class CliPaths : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/cli_paths_XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    std::ofstream(dir_ + "/leg.yaml") << "a: 1\n";
  }
  void TearDown() override { fs::remove_all(dir_); }

  // A tool with one input (--config, required), one input with a default (--settings)
  // and two outputs (--json, --csv), run on `args`; returns the exit code, sets ran_
  // when the body ran and keeps stderr in err_.
  int run_tool(const std::vector<std::string>& args) {
    CLI::App app{"test tool", "tool"};
    std::string config, settings = dir_ + "/leg.yaml", json, csv;
    input_file(app.add_option("--config", config, "input"))->required();
    input_file(app.add_option("--settings", settings, "input with a default"))->capture_default_str();
    output_file(app.add_option("--json", json, "output"));
    output_file(app.add_option("--csv", csv, "output"));
    std::vector<std::string> argv_s{"tool"};
    argv_s.insert(argv_s.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& s : argv_s) argv.push_back(s.data());
    ran_ = false;
    ::testing::internal::CaptureStderr();
    const int rc = run(app, static_cast<int>(argv.size()), argv.data(), [&] {
      ran_ = true;
      return 0;
    });
    err_ = ::testing::internal::GetCapturedStderr();
    return rc;
  }
  std::string dir_, err_;
  bool ran_ = false;
};

TEST_F(CliPaths, DistinctPathsRunTheBody) {
  EXPECT_EQ(run_tool({"--config", dir_ + "/leg.yaml", "--json", dir_ + "/a.json", "--csv", dir_ + "/a.csv"}), 0) << err_;
  EXPECT_TRUE(ran_);
}

TEST_F(CliPaths, TwoOutputsOnOneFileAreRefusedNamingBoth) {
  const std::string leg = dir_ + "/leg.yaml";
  // Spelt alike, with ./, and with .. (no file there yet: compared as resolved paths).
  for (const auto& [a, b] : std::vector<std::pair<std::string, std::string>>{
           {dir_ + "/f", dir_ + "/f"}, {dir_ + "/f", dir_ + "/./f"}, {dir_ + "/f", dir_ + "/../" + fs::path(dir_).filename().string() + "/f"}}) {
    EXPECT_EQ(run_tool({"--config", leg, "--json", a, "--csv", b}), kExitUsage) << a << " " << b;
    EXPECT_FALSE(ran_) << "refused before any work";
    EXPECT_NE(err_.find("--csv"), std::string::npos) << err_;
    EXPECT_NE(err_.find("--json"), std::string::npos) << err_;
    EXPECT_NE(err_.find("each output needs its own path"), std::string::npos) << err_;
  }
  EXPECT_FALSE(fs::exists(dir_ + "/f"));
}

TEST_F(CliPaths, AnOutputOnAnInputIsRefusedNamingBoth) {
  const std::string leg = dir_ + "/leg.yaml";
  fs::create_hard_link(leg, dir_ + "/hard.yaml");
  fs::create_symlink(leg, dir_ + "/soft.yaml");
  for (const std::string& out : {leg, dir_ + "/hard.yaml", dir_ + "/soft.yaml", dir_ + "/./leg.yaml"}) {
    EXPECT_EQ(run_tool({"--config", leg, "--csv", out}), kExitUsage) << out;
    EXPECT_FALSE(ran_);
    EXPECT_NE(err_.find("--csv: " + out + " is the input --config"), std::string::npos) << err_;
  }
  // An input's default counts: --settings defaults to leg.yaml.
  std::ofstream(dir_ + "/other.yaml") << "b: 2\n";
  EXPECT_EQ(run_tool({"--config", dir_ + "/other.yaml", "--json", leg}), kExitUsage);
  EXPECT_NE(err_.find("is the input --settings"), std::string::npos) << err_;
  std::ifstream in(leg);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), "a: 1\n") << "the input is untouched";
}

TEST_F(CliPaths, TwoOutputFilesOnOneTargetAreRefused) {
  const std::string f = dir_ + "/out.csv";
  {
    OutputFile first("--json", f);
    EXPECT_THROW(OutputFile("--csv", dir_ + "/./out.csv"), UsageError);
    first.stream() << "first\n";
    first.commit();
  }
  OutputFile again("--csv", f);  // the first is gone: the target is free again
  again.stream() << "second\n";
  again.commit();
  std::ifstream in(f);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), "second\n");
}

// commit_all is not strictly all or nothing (cli.hpp): a rename failing part-way (here
// the second target became a directory after the outputs were opened) throws naming
// that output; the first is already in place and stays, and the second's temporary is
// removed.
TEST_F(CliPaths, ARenameFailingPartWayNamesItsOutputAndKeepsTheEarlierOnes) {
  const std::string json = dir_ + "/out.json", csv = dir_ + "/out.csv";
  {
    OutputFile a("--json", json), b("--csv", csv);
    a.stream() << "{}\n";
    b.stream() << "x\n";
    fs::create_directory(csv);
    try {
      commit_all({&a, &b});
      ADD_FAILURE() << "a rename onto a directory succeeded";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("--csv: cannot rename into " + csv), std::string::npos) << e.what();
    }
  }
  std::ifstream in(json);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), "{}\n") << "the first output stays in place";
  EXPECT_TRUE(fs::is_directory(csv));
  std::size_t entries = 0;
  for (const auto& e : fs::directory_iterator(dir_)) entries += e.path().filename().string().find(".partial.") != std::string::npos;
  EXPECT_EQ(entries, 0u) << "no temporary left";
}

// A failed plot script is reported in one line: the exception (a traceback's last line)
// even when something came before the traceback (matplotlib's font-cache notice was
// reported instead), and the first line when there is no traceback. The scripts run on
// a fake matplotlib (on PYTHONPATH) that prints that notice and fails.
TEST_F(CliPaths, AFailedPlotScriptIsReportedByItsExceptionWhateverComesFirst) {
  const fs::path fake = fs::path(dir_) / "fake" / "matplotlib";
  fs::create_directories(fake);
  const char* old = std::getenv("PYTHONPATH");
  const std::string saved = old ? old : "";
  ASSERT_EQ(setenv("PYTHONPATH", (fs::path(dir_) / "fake").c_str(), 1), 0);
  auto failure = [&](const std::string& fake_init) {
    std::ofstream(fake / "__init__.py") << fake_init;
    try {
      run_plot_script("plot_impact_map.py", {dir_ + "/map.csv", dir_ + "/map.png", ""}, "--plot map.png");
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  const std::string notice = "import sys\nsys.stderr.write('Matplotlib is building the font cache; this may take a moment.\\n')\n";
  std::string m = failure(notice + "raise RuntimeError('the fake matplotlib has no backend')\n");
  EXPECT_NE(m.find("--plot map.png: plot script plot_impact_map.py failed (exit status 1): RuntimeError: the fake matplotlib "
                   "has no backend; nothing written"),
            std::string::npos)
      << m;
  EXPECT_EQ(m.find("font cache"), std::string::npos) << m;
  // No traceback (the script exits with a message): its first line.
  m = failure(notice + "sys.stderr.write('second line\\n')\nsys.exit(3)\n");
  EXPECT_NE(m.find("failed (exit status 3): Matplotlib is building the font cache; this may take a moment.; nothing written"),
            std::string::npos)
      << m;
  if (old) setenv("PYTHONPATH", saved.c_str(), 1);
  else unsetenv("PYTHONPATH");
}

// An interrupted run leaves no temporary: a child with two outputs written and not
// committed (one committed before) is stopped by each cleanup signal; it dies of that
// signal, its temporaries are gone, the committed output stays.
TEST_F(CliPaths, ASignalRemovesTheTemporariesAndKillsTheTool) {
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
    SCOPED_TRACE(sig);
    fs::remove_all(dir_);
    fs::create_directory(dir_);
    int ready[2];
    ASSERT_EQ(pipe(ready), 0);
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      close(ready[0]);
      OutputFile done("--done", dir_ + "/done.json");
      done.stream() << "{}\n";
      done.commit();
      OutputFile a("--json", dir_ + "/a.json"), b("--csv", dir_ + "/b.csv");
      a.stream() << "partial";
      b.stream() << "partial";
      a.close();  // written out, as a long run's first output would be
      if (write(ready[1], "x", 1) != 1) _exit(3);
      pause();    // until the signal
      _exit(4);   // not reached: the handler re-raises the signal
    }
    close(ready[1]);
    char c = 0;
    ASSERT_EQ(read(ready[0], &c, 1), 1);
    close(ready[0]);
    std::size_t partial = 0;
    for (const auto& e : fs::directory_iterator(dir_)) partial += e.path().filename().string().find(".partial.") != std::string::npos;
    EXPECT_EQ(partial, 2u) << "the two temporaries exist while the child runs";
    kill(pid, sig);
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == sig) << status;
    std::vector<std::string> left;
    for (const auto& e : fs::directory_iterator(dir_)) left.push_back(e.path().filename().string());
    EXPECT_EQ(left, std::vector<std::string>{"done.json"});
  }
}

// Progress prints its first and its last report and at most one line a second between:
// 1000 reports in a tight loop (microseconds) give the two ends and far fewer than 1000
// lines (each would need a second's stall before it); quiet prints nothing.
TEST(Progress, PrintsTheEndsAndAtMostOneLineASecondBetween) {
  std::ostringstream captured;
  std::streambuf* const saved = std::cerr.rdbuf(captured.rdbuf());
  Progress progress("tool", 1000, "steps", false);
  for (int done = 1; done <= 1000; ++done) progress.report(done);
  Progress quiet("quiet", 3, "steps", true);
  for (int done = 1; done <= 3; ++done) quiet.report(done);
  std::cerr.rdbuf(saved);
  const std::string text = captured.str();
  EXPECT_EQ(text.find("tool: 1/1000 steps, "), 0u) << text;
  EXPECT_NE(text.find("tool: 1000/1000 steps, "), std::string::npos) << text;
  EXPECT_LT(std::count(text.begin(), text.end(), '\n'), 100) << text;
  EXPECT_EQ(text.find("quiet"), std::string::npos) << text;
}

}  // namespace
}  // namespace springbok::cli
