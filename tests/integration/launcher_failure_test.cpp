// Issue 11: the launcher notices a teacher station that cannot start or dies, stops
// with a clear error and leaves no process behind, also with stdout piped; and it never
// deletes a database holding corrections without exporting a copy into results/.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "support/test_support.hpp"

namespace cdemo {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

struct Piped {
  int status = -1;
  std::string output;
  double seconds = 0.0;
};

// Runs `command` with stdout (and stderr) into a pipe that this process reads, as
// `cdemo_experiment ... | tee` would. stdin is /dev/null.
Piped run_piped(const std::string& command) {
  Piped out;
  const auto start = std::chrono::steady_clock::now();
  FILE* pipe = popen(("timeout -s KILL 120 " + command + " </dev/null 2>&1").c_str(), "r");
  if (pipe == nullptr) return out;
  std::array<char, 4096> buffer{};
  while (std::fgets(buffer.data(), buffer.size(), pipe) != nullptr) out.output += buffer.data();
  const int raw = pclose(pipe);
  out.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + WTERMSIG(raw);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

std::string launcher_command(const test::TempDir& dir, const std::string& teacher,
                             const std::string& bin_dir) {
  std::string command = test::binary("deploy/experiment/cdemo_experiment") + " --cases " +
                        test::source_path("scenarios/case1.yaml") +
                        " --protocol fixed --no-beyond --demo-trials 2 --eval-trials 1" +
                        " --results-dir " + dir.file("results") + " --data-dir " +
                        dir.file("data") + " --domain " + std::to_string(test::unique_domain_id()) +
                        " --no-progress --teacher " + teacher;
  if (!bin_dir.empty()) command += " --bin-dir " + bin_dir;
  return command;
}

bool wait_for_no_process(const std::string& needle) {
  return test::wait_until([&] { return test::processes_mentioning(needle) == 0; }, 10s);
}

TEST(Launcher, StopsAtOnceWhenTheInteractiveStationCannotHaveTheTerminal) {
  test::TempDir dir;
  const auto run = run_piped(launcher_command(dir, "tui", ""));
  EXPECT_EQ(run.status, 2) << run.output;
  EXPECT_NE(run.output.find("--teacher tui opens the station in this terminal"), std::string::npos)
      << run.output;
  EXPECT_NE(run.output.find("--teacher external"), std::string::npos) << run.output;
  EXPECT_LT(run.seconds, 20.0);
  EXPECT_TRUE(wait_for_no_process(dir.path().string()));
}

// A bin dir whose teacher_station fails at start (the real robot_agent and store).
std::string bin_dir_with_a_failing_station(const test::TempDir& dir) {
  const fs::path bin = dir.path() / "bin";
  fs::create_directories(bin / "robot_agent/app");
  fs::create_directories(bin / "corrections_store");
  fs::create_directories(bin / "teacher_station");
  fs::create_symlink(test::binary("robot_agent/app/robot_agent"),
                     bin / "robot_agent/app/robot_agent");
  fs::create_symlink(test::binary("corrections_store/corrections_store"),
                     bin / "corrections_store/corrections_store");
  const fs::path station = bin / "teacher_station/teacher_station";
  std::ofstream(station) << "#!/bin/sh\necho 'station: cannot open the display' >&2\nexit 3\n";
  fs::permissions(station, fs::perms::owner_all);
  return bin.string();
}

TEST(Launcher, NoticesAStationThatExitsAndStopsEverything) {
  test::TempDir dir;
  const auto bin = bin_dir_with_a_failing_station(dir);
  const auto run = run_piped(launcher_command(dir, "approve-all", bin));
  EXPECT_EQ(run.status, 1) << run.output;
  EXPECT_NE(run.output.find("the teacher station"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("exited with status 3"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("cannot open the display"), std::string::npos) << run.output;
  // Robots wait 20 s for a teacher and 5 s per decision: noticing must be quicker.
  EXPECT_LT(run.seconds, 20.0) << run.output;
  EXPECT_TRUE(wait_for_no_process(dir.path().string())) << "a store or robot was left behind";
}

TEST(Launcher, ExportsADatabaseWithCorrectionsBeforeStartingFresh) {
  test::TempDir dir;
  fs::create_directories(dir.path() / "data");
  const std::string db = dir.file("data/corrections.db");
  test::ChildProcess import(
      test::binary("corrections_store/corrections_store"),
      {"--db", db, "import", "--create", test::source_path("docs/examples/corrections.json")},
      dir.file("import"));
  ASSERT_EQ(import.wait(30s), 0) << import.stderr_text();
  const auto bin = bin_dir_with_a_failing_station(dir);
  const auto run = run_piped(launcher_command(dir, "approve-all", bin));
  const fs::path copy = dir.path() / "results/previous_corrections.json";
  ASSERT_TRUE(fs::exists(copy)) << run.output;
  std::ifstream in(copy);
  const auto exported = nlohmann::json::parse(in);
  EXPECT_GT(exported.at("corrections").size(), 0U);
  EXPECT_NE(run.output.find("live corrections: exported to"), std::string::npos) << run.output;
  EXPECT_TRUE(wait_for_no_process(dir.path().string()));
}

}  // namespace
}  // namespace cdemo
