// cdemo_replay: replays observed states through the decision core and explains each
// decision. Formats: docs/formats.md.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "cdemo/formats/config_files.hpp"
#include "cdemo/formats/json_formats.hpp"
#include "cdemo/replay/replay.hpp"
#include "cdemo/replay/session_replay.hpp"
#include "cdemo/util/logging.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "Replays observed states (JSON Lines) against a corrections file and prints, per line, the "
      "hand-coded decision, the best matching correction and the final decision with its reason."};
  std::string input = "-";
  std::string corrections_path;
  std::string config_path;
  std::string log_level = "warn";
  std::string session_path;
  bool all_answers = false;
  app.add_option("states", input, "JSON Lines file of observed states, or - for stdin")
      ->capture_default_str();
  app.add_option("-c,--corrections", corrections_path,
                 "corrections file (JSON, docs/formats.md); without it the database is empty");
  app.add_option("--config", config_path, "decision parameters (YAML); default: the paper's");
  app.add_option("--session", session_path,
                 "instead of states: re-decide every answered request of this session file "
                 "under --config and list the answers that would change (docs/formats.md)");
  app.add_flag("--all", all_answers, "with --session: list every answer, changed or not");
  app.add_option("--log-level", log_level, cdemo::util::kLogLevelHelp)->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  if (auto logging = cdemo::util::init_logging("replay", log_level); !logging) {
    std::cerr << logging.error().message << "\n";
    return 2;
  }
  auto loaded = cdemo::formats::decision_config_or_default(config_path);
  if (!loaded) {
    spdlog::error("{}", loaded.error().message);
    return 2;
  }
  const cdemo::core::DecisionConfig config = loaded.value();
  if (!session_path.empty()) {
    if (!corrections_path.empty() || input != "-") {
      spdlog::error("--session replays the session's own corrections: no states or -c with it");
      return 2;
    }
    auto recorded = cdemo::session::read(session_path, config);
    if (!recorded) {
      spdlog::error("{}", recorded.error().message);
      return 2;
    }
    const cdemo::core::CorrectiveDecider decider(config);
    (void)cdemo::replay::replay_session(recorded.value(), decider, std::cout, all_answers);
    std::cout.flush();
    return 0;
  }
  cdemo::core::CorrectionDatabase database(config);
  if (!corrections_path.empty()) {
    auto file = cdemo::formats::read_corrections_file(corrections_path, config);
    if (!file) {
      spdlog::error("{}", file.error().message);
      return 2;
    }
    for (const auto& c : file.value().corrections) {
      if (auto applied = database.apply(c); !applied) {
        spdlog::error("{}: {}", corrections_path, applied.error().message);
        return 2;
      }
    }
    spdlog::info("{}: {} live corrections at revision {}", corrections_path, database.size(),
                 file.value().revision);
  }
  const cdemo::core::CorrectiveDecider decider(config);
  std::ifstream file_in;
  std::istream* in = &std::cin;
  if (input != "-") {
    // A directory opens as a stream that reads nothing: refuse it by name.
    if (std::error_code ec; std::filesystem::is_directory(input, ec)) {
      spdlog::error("{}: is a directory", input);
      return 2;
    }
    // A FIFO with no writer would block for ever (issue 26); a pipe comes on stdin.
    if (std::error_code ec;
        std::filesystem::exists(input, ec) && !std::filesystem::is_regular_file(input, ec)) {
      spdlog::error("{}: is not a regular file ({}); give - to read a pipe on stdin", input,
                    std::filesystem::is_fifo(input, ec) ? "a FIFO" : "a special file");
      return 2;
    }
    file_in.open(input);
    if (!file_in) {
      spdlog::error("{}: cannot open for reading", input);
      return 2;
    }
    in = &file_in;
  }
  const auto stats = cdemo::replay::replay_states(*in, std::cout, std::cerr, decider, database,
                                                  input == "-" ? "stdin" : input);
  std::cout.flush();
  if (stats.failed > 0) {
    std::cerr << stats.failed << " of " << stats.lines << " lines failed\n";
    return 1;
  }
  return 0;
}
