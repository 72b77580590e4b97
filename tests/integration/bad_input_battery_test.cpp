// The bad-input battery (issue 26): every kind of hostile or mistaken input the issue
// lists, given to the real programs. Each input must be refused with a non-zero exit
// and a message that names what and where (file, line, field or key); no program may
// crash, hang, or accept it silently. The test prints the counts the issue asks for:
// inputs tried, crashes, hangs, unclear errors.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <string>
#include <vector>

#include "support/test_support.hpp"

namespace cdemo {
namespace {

using namespace std::chrono_literals;

const char* const kStore = "corrections_store/corrections_store";
const char* const kAgent = "robot_agent/app/robot_agent";
const char* const kStation = "teacher_station/teacher_station";
const char* const kExperiment = "deploy/experiment/cdemo_experiment";
const char* const kBounds = "deploy/experiment/cdemo_policy_bounds";
const char* const kReplay = "robot_agent/replay/cdemo_replay";

// One input: the program, its arguments ({dir} is the case's folder), the files to
// make first, and the words the error must hold ({dir} expanded too).
struct BadInput {
  std::string name;
  std::string program;
  std::vector<std::string> args;
  std::function<void(const std::string& dir)> prepare;
  std::vector<std::string> expect;
};

std::string expand(std::string text, const std::string& dir) {
  for (auto at = text.find("{dir}"); at != std::string::npos; at = text.find("{dir}")) {
    text.replace(at, 5, dir);
  }
  return text;
}

void write(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

std::function<void(const std::string&)> file(const std::string& name, const std::string& text) {
  return [name, text](const std::string& dir) { write(dir + "/" + name, text); };
}

std::function<void(const std::string&)> fifo(const std::string& name) {
  return [name](const std::string& dir) { ::mkfifo((dir + "/" + name).c_str(), 0600); };
}

// A real corrections database at {dir}/c.db, made by the store's own import.
std::function<void(const std::string&)> database() {
  return [](const std::string& dir) {
    test::ChildProcess import(test::binary(kStore),
                              {"--db", dir + "/c.db", "import", "--create", "--probe-ms", "0",
                               test::source_path("docs/examples/corrections.json")},
                              dir + "/import");
    ASSERT_EQ(import.wait(60s), 0) << import.stderr_text();
  };
}

std::string correction(const std::string& teacher, const std::string& goal_dist = "3.0",
                       const std::string& extra = "") {
  return "{\"format\": \"cdemo-corrections\", \"version\": 1, \"corrections\": [\n"
         "{\"id\": 1, \"point\": \"action\", \"action\": \"shoot\", \"teacher\": \"" +
         teacher + "\"" + extra +
         ", \"state\": {\"slot_dist\": [1,1,1,1,1,1,1,1,1,1,1,1,1,1,1], "
         "\"goal_flags\": [0,0,0,0,0,0,0,1,0,0,0,0,0,0,0], \"goal_angle\": 0.1, "
         "\"goal_dist\": " +
         goal_dist + "}}\n]}\n";
}

std::string state_line(const std::string& first_slot) {
  return "{\"slot_dist\": [" + first_slot +
         ",1,1,1,1,1,1,1,1,1,1,1,1,1,1], \"goal_flags\": [0,0,0,0,0,0,0,1,0,0,0,0,0,0,0], "
         "\"goal_angle\": 0.1, \"goal_dist\": 3.0}\n";
}

std::string scenario_text() {
  std::ifstream in(test::source_path("scenarios/case1.yaml"));
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::vector<std::string> agent_run(std::vector<std::string> extra) {
  std::vector<std::string> args{"--trials", "1", "--no-progress", "--mode", "ha"};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

std::vector<BadInput> battery() {
  const std::string typo = "# a settings file\nsecurity_dir = /etc/cdemo/security/x\n";
  const std::string case1 = test::source_path("scenarios/case1.yaml");
  std::vector<BadInput> b;
  // Settings files (every program that reads one).
  // The programs with DDS Security also say which key was meant.
  for (const auto& [name, program] : std::vector<std::pair<std::string, std::string>>{
           {"store", kStore}, {"robot_agent", kAgent}, {"teacher_station", kStation}}) {
    b.push_back({"settings typo: " + name,
                 program,
                 {"--settings", "{dir}/s.ini"},
                 file("s.ini", typo),
                 {"{dir}/s.ini:2: unknown key 'security_dir' (did you mean 'security-dir'?)"}});
  }
  for (const auto& [name, program] : std::vector<std::pair<std::string, std::string>>{
           {"cdemo_experiment", kExperiment}, {"cdemo_policy_bounds", kBounds}}) {
    b.push_back({"settings typo: " + name,
                 program,
                 {"--settings", "{dir}/s.ini"},
                 file("s.ini", typo),
                 {"{dir}/s.ini:2: unknown key 'security_dir'"}});
  }
  b.push_back({"binary settings",
               kStore,
               {"--settings", "{dir}/s.ini"},
               file("s.ini", std::string("\x7f"
                                         "ELF\x02\x01\x01\x00\x00garbage",
                                         16)),
               {"{dir}/s.ini:1: a control character"}});
  b.push_back({"garbage settings line",
               kAgent,
               {"--settings", "{dir}/s.ini"},
               file("s.ini", "trials = 3\nthis is not a setting\n"),
               {"{dir}/s.ini:2: not 'key = value'"}});
  b.push_back({"settings FIFO",
               kStore,
               {"--settings", "{dir}/s.ini"},
               fifo("s.ini"),
               {"{dir}/s.ini: the settings file is not a regular file"}});
  // FIFOs and other non-regular inputs.
  b.push_back({"FIFO import file",
               kStore,
               {"--db", "{dir}/c.db", "--probe-ms", "0", "import", "--create", "{dir}/in.json"},
               fifo("in.json"),
               {"{dir}/in.json: is not a regular file (a FIFO)"}});
  b.push_back({"FIFO --scenario",
               kAgent,
               agent_run({"--scenario", "{dir}/s.yaml"}),
               fifo("s.yaml"),
               {"{dir}/s.yaml: is not a regular file (a FIFO)"}});
  b.push_back({"FIFO --config",
               kAgent,
               agent_run({"--scenario", case1, "--config", "{dir}/c.yaml"}),
               fifo("c.yaml"),
               {"{dir}/c.yaml: is not a regular file (a FIFO)"}});
  b.push_back({"FIFO --corrections",
               kAgent,
               {"--scenario", case1, "--trials", "1", "--mode", "ha+cd", "--corrections",
                "{dir}/c.json", "--no-plot"},
               fifo("c.json"),
               {"{dir}/c.json: is not a regular file (a FIFO)"}});
  b.push_back({"FIFO replay states",
               kReplay,
               {"{dir}/s.jsonl"},
               fifo("s.jsonl"),
               {"{dir}/s.jsonl: is not a regular file (a FIFO)"}});
  b.push_back({"character device as scenario",
               kAgent,
               agent_run({"--scenario", "/dev/zero"}),
               nullptr,
               {"/dev/zero: is not a regular file (a character device)"}});
  // JSON.
  b.push_back({"duplicate JSON key",
               kStore,
               {"--db", "{dir}/c.db", "--probe-ms", "0", "import", "--create", "{dir}/d.json"},
               file("d.json", correction("t", "3.0", ", \"action\": \"dribble\"")),
               {"{dir}/d.json:2:", "duplicate key 'action'"}});
  b.push_back({"duplicate JSON key in a state line",
               kReplay,
               {"{dir}/s.jsonl"},
               file("s.jsonl", state_line("1") + "{\"goal_dist\": 1, \"goal_dist\": 2}\n"),
               {"{dir}/s.jsonl:2:", "duplicate key 'goal_dist'"}});
  b.push_back({"JSON number overflow (corrections)",
               kStore,
               {"--db", "{dir}/c.db", "--probe-ms", "0", "import", "--create", "{dir}/o.json"},
               file("o.json", correction("t", "1e999")),
               {"{dir}/o.json:2:", "goal_dist: the number 1e999 is out of range"}});
  b.push_back({"JSON number overflow (states)",
               kReplay,
               {"{dir}/s.jsonl"},
               file("s.jsonl", state_line("1") + state_line("1e999")),
               {"{dir}/s.jsonl:2:", "slot_dist: the number 1e999 is out of range"}});
  b.push_back({"beyond float (1e39)",
               kReplay,
               {"{dir}/s.jsonl"},
               file("s.jsonl", state_line("1e39")),
               {"{dir}/s.jsonl:1", "slot_dist[0]: beyond the range of a float"}});
  b.push_back(
      {"state line over 1 MiB",
       kReplay,
       {"{dir}/s.jsonl"},
       file("s.jsonl", state_line("1") + "{\"x\": \"" + std::string(1100000, 'a') + "\"}\n"),
       {"{dir}/s.jsonl:2:", "more than the limit"}});
  b.push_back({"control character in teacher",
               kStore,
               {"--db", "{dir}/c.db", "--probe-ms", "0", "import", "--create", "{dir}/t.json"},
               file("t.json", correction("al\\u0001ice")),
               {"{dir}/t.json:2:", "teacher: control character 1"}});
  b.push_back({"NUL in teacher",
               kStore,
               {"--db", "{dir}/c.db", "--probe-ms", "0", "import", "--create", "{dir}/t.json"},
               file("t.json", correction("al\\u0000ice")),
               {"{dir}/t.json:2:", "teacher: control character 0"}});
  // YAML.
  b.push_back({"huge neighbour_weights",
               kAgent,
               agent_run({"--scenario", case1, "--config", "{dir}/c.yaml"}),
               file("c.yaml", "tau: 0.5\nneighbour_weights: [1e308, 1, 1]\n"),
               {"{dir}/c.yaml:2:", "neighbour_weights", "[0, 1e6]"}});
  b.push_back({"second YAML document (scenario)",
               kAgent,
               agent_run({"--scenario", "{dir}/s.yaml"}),
               file("s.yaml", scenario_text() + "\n---\nname: other\n"),
               {"{dir}/s.yaml:", "a second YAML document"}});
  b.push_back({"second YAML document (config)",
               kAgent,
               agent_run({"--scenario", case1, "--config", "{dir}/c.yaml"}),
               file("c.yaml", "tau: 0.5\n---\ntau: 0.9\n"),
               {"{dir}/c.yaml:2:", "a second YAML document"}});
  b.push_back({"unterminated YAML quote",
               kAgent,
               agent_run({"--scenario", "{dir}/s.yaml"}),
               file("s.yaml", "name: \"case one\n" + scenario_text()),
               {"{dir}/s.yaml:1:7:", "does not end on its line"}});
  b.push_back({"complex YAML key",
               kAgent,
               agent_run({"--scenario", case1, "--config", "{dir}/c.yaml"}),
               file("c.yaml", "? [tau, k]\n: 0.5\n"),
               {"{dir}/c.yaml:1:", "a key must be a plain name"}});
  // Outputs (never onto a database, a FIFO without a reader refused at once).
  b.push_back({"export ''",
               kStore,
               {"--db", "{dir}/c.db", "export", ""},
               database(),
               {"the output path is empty"}});
  b.push_back({"export onto the database",
               kStore,
               {"--db", "{dir}/c.db", "export", "{dir}/c.db"},
               database(),
               {"{dir}/c.db: refusing to write an output onto"}});
  b.push_back({"export onto the -wal",
               kStore,
               {"--db", "{dir}/c.db", "export", "{dir}/c.db-wal"},
               database(),
               {"{dir}/c.db-wal: refusing to write an output onto"}});
  b.push_back({"--decisions onto a database",
               kAgent,
               agent_run({"--scenario", case1, "--no-plot", "--decisions", "{dir}/c.db"}),
               database(),
               {"--decisions: {dir}/c.db: refusing to replace an SQLite database"}});
  b.push_back({"--results onto a -wal name",
               kAgent,
               agent_run({"--scenario", case1, "--no-plot", "--results", "{dir}/c.db-wal"}),
               database(),
               {"--results: {dir}/c.db-wal: refusing", "side file"}});
  b.push_back({"--plot onto a FIFO nobody reads",
               kAgent,
               agent_run({"--scenario", case1, "--plot", "{dir}/p.png"}),
               fifo("p.png"),
               {"{dir}/p.png: a FIFO that no process reads"}});
  b.push_back({"--decisions onto a FIFO nobody reads",
               kAgent,
               agent_run({"--scenario", case1, "--no-plot", "--decisions", "{dir}/d.jsonl"}),
               fifo("d.jsonl"),
               {"{dir}/d.jsonl: a FIFO that no process reads"}});
  return b;
}

TEST(BadInputBattery, EveryInputIsRefusedClearlyWithoutACrashOrAHang) {
  int tried = 0;
  int crashes = 0;
  int hangs = 0;
  int unclear = 0;
  int case_number = 0;
  int missing = 0;
  for (const auto& input : battery()) {
    // Against another tree's programs (CDEMO_TEST_PROGRAMS_DIR) one may be absent.
    if (!std::filesystem::exists(test::binary(input.program))) {
      ++missing;
      ADD_FAILURE() << input.name << ": no program " << test::binary(input.program);
      continue;
    }
    test::TempDir dir;
    const std::string d = dir.path().string();
    if (input.prepare) input.prepare(d);
    std::vector<std::string> args;
    for (const auto& a : input.args) args.push_back(expand(a, d));
    const bool uses_dds = input.program == kStore || input.program == kAgent ||
                          input.program == kStation || input.program == kExperiment;
    if (uses_dds) args.insert(args.end(), {"--domain", std::to_string(test::unique_domain_id())});
    ++tried;
    test::ChildProcess p(test::binary(input.program), args,
                         d + "/run" + std::to_string(++case_number));
    const int code = p.wait(20s);
    if (code == -1) (void)p.terminate(2s);
    const std::string said = p.stderr_text() + p.stdout_text();
    const bool sanitizer = said.find("Sanitizer") != std::string::npos ||
                           said.find("runtime error:") != std::string::npos ||
                           said.find("terminate called") != std::string::npos;
    if (code == -1) {
      ++hangs;
      ADD_FAILURE() << input.name << ": no exit within 20 s";
    } else if (code >= 128 || code == 66 || sanitizer) {
      ++crashes;
      ADD_FAILURE() << input.name << ": crashed (exit " << code << "):\n" << said;
    } else {
      bool clear = code != 0;
      for (const auto& words : input.expect) {
        clear = clear && said.find(expand(words, d)) != std::string::npos;
      }
      if (!clear) {
        ++unclear;
        ADD_FAILURE() << input.name << ": exit " << code << ", expected every one of:\n  " << [&] {
          std::string all;
          for (const auto& w : input.expect) all += expand(w, d) + "\n  ";
          return all;
        }() << "in:\n" << said;
      }
    }
  }
  std::cout << "bad-input battery: " << tried << " inputs tried, " << crashes << " crashes, "
            << hangs << " hangs, " << unclear << " unclear errors"
            << (missing > 0 ? ", " + std::to_string(missing) + " not run (no program)" : "")
            << "\n";
  EXPECT_EQ(crashes + hangs + unclear, 0);
}

}  // namespace
}  // namespace cdemo
