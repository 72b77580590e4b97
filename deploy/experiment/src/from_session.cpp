#include "from_session.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <filesystem>

#include "cdemo/formats/config_files.hpp"
#include "cdemo/formats/json_formats.hpp"
#include "cdemo/session/session.hpp"
#include "cdemo/util/child_process.hpp"

namespace cdemo::experiment {

namespace {

core::DecisionConfig decision_config_of(const ExperimentOptions& o) {
  core::DecisionConfig config;
  if (!o.decision_config.empty()) {
    auto loaded = formats::load_decision_config(o.decision_config);
    if (!loaded) throw std::runtime_error(loaded.error().message);
    config = loaded.value();
  }
  return config;
}

}  // namespace

SessionTaught load_session_corrections(const ExperimentOptions& o,
                                       const std::vector<std::string>& engine,
                                       const std::string& db, const std::string& results) {
  using namespace std::chrono_literals;
  auto session = session::read(o.from_session, decision_config_of(o));
  if (!session) throw std::runtime_error("--from-session: " + session.error().message);
  // Approvals too, as their own kind and in answer order, so that the ids are those
  // of the session's store and HA+CD+AV finds the approvals in the store.
  formats::CorrectionsFile file;
  file.corrections = session::answers_as_stored(session.value());
  if (o.store_backend == "etcd") {
    // The etcd engine does not keep approvals (docs/store.md, "Approvals"): it would
    // refuse the whole import. The corrections keep the session's order.
    std::erase_if(file.corrections, [](const core::Correction& c) {
      return c.kind == core::CorrectionKind::kApproval;
    });
    spdlog::warn("{}: the etcd engine keeps no approvals; importing the corrections only",
                 o.from_session);
  }
  const auto approvals = static_cast<std::size_t>(std::count_if(
      file.corrections.begin(), file.corrections.end(),
      [](const core::Correction& c) { return c.kind == core::CorrectionKind::kApproval; }));
  const std::string path = results + "/session_corrections.json";
  if (auto written = formats::write_corrections_file(path, file); !written) {
    throw std::runtime_error(written.error().message);
  }
  spdlog::info("{}: {} requests, {} answers, {} corrections taught, {} approvals; evaluating them",
               o.from_session, session.value().requests.size(), session.value().answers.size(),
               file.corrections.size() - approvals, approvals);
  // etcd: the launcher cleared the prefix (or started a new cluster) before this.
  if (o.store_backend != "etcd" && std::filesystem::exists(db)) {
    throw std::runtime_error(db +
                             " exists: --from-session needs a fresh database (drop --reuse-db)");
  }
  SessionTaught taught;
  taught.corrections = file.corrections.size() - approvals;
  for (const auto& t : session.value().trials) {
    ++taught.trials;
    taught.simulated_s += t.time_s;
  }
  if (file.corrections.empty()) return taught;
  std::vector<std::string> args = engine;
  args.insert(args.end(), {"--log-level", "warn", "import", path, "--create"});
  util::ChildProcess importer(
      (std::filesystem::path(o.bin_dir) / "corrections_store/corrections_store").string(), args,
      results + "/logs/session_import");
  const int status = importer.wait(300s);
  if (status != 0) {
    if (status < 0) (void)importer.terminate(2s);
    const std::string where = o.store_backend == "etcd" ? "etcd " + o.etcd_prefix : db;
    throw std::runtime_error("importing " + path + " into " + where + " failed (status " +
                             std::to_string(status) + ", see " + results +
                             "/logs/session_import.err)");
  }
  return taught;
}

}  // namespace cdemo::experiment
