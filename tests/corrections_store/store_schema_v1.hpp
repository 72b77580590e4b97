#pragma once

#include <sqlite3.h>

#include <filesystem>
#include <string>
#include <vector>

#include "cdemo/core/result.hpp"
#include "cdemo/core/types.hpp"
#include "cdemo/store/store.hpp"

// For migration tests: a file of an older schema (1 to 4; 1 is the first released
// layout), made by adding the corrections through the engine and then undoing the
// engine's migrations (store.cpp: kMigrateV1ToV2, kMigrateV2ToV3 with the counters in
// meta, kMigrateV3ToV4 with the store_uuid, kMigrateV4ToV5 with the kind column). Fails if the file
// exists.
namespace cdemo::store_test {

// Takes a current file back to schema `version` (1, 2, 3 or 4). Request rows keep their
// client_id (the helpers below write them with incarnation 0).
inline Result<void> undo_migrations(const std::string& path, int version) {
  // Schema 5's kind column and approval counters go first (the file must hold no
  // approval: an older schema has none).
  std::string sql =
      "BEGIN; ALTER TABLE versions DROP COLUMN kind; DELETE FROM meta WHERE key IN "
      "('count_approvals', 'count_live_approvals'); ";
  if (version <= 3) {
    sql +=
        "DELETE FROM meta WHERE key = 'store_uuid'; "
        "CREATE TABLE requests_v2(client_id INTEGER NOT NULL, request_id INTEGER NOT NULL, "
        "revision INTEGER NOT NULL, correction_id INTEGER NOT NULL, conflicts TEXT NOT NULL "
        "DEFAULT '', PRIMARY KEY(client_id, request_id)) WITHOUT ROWID; "
        "INSERT INTO requests_v2 SELECT client_id, request_id, revision, correction_id, "
        "conflicts FROM requests; DROP TABLE requests; "
        "ALTER TABLE requests_v2 RENAME TO requests; ";
  }
  if (version <= 2) sql += "DROP TABLE conflicts; DELETE FROM meta WHERE key LIKE 'count_%'; ";
  if (version == 1) {
    sql += "DROP INDEX versions_by_correction; ALTER TABLE requests DROP COLUMN conflicts; ";
  }
  sql += "PRAGMA user_version = " + std::to_string(version) + "; COMMIT";
  sqlite3* db = nullptr;
  Result<void> result = ok_result();
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr) != SQLITE_OK ||
      sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr) != SQLITE_OK) {
    result = Error{path + ": " + sqlite3_errmsg(db)};
  }
  sqlite3_close_v2(db);
  return result;
}

inline Result<void> write_schema_file(const std::string& path,
                                      const std::vector<core::Correction>& corrections,
                                      int version) {
  if (std::filesystem::exists(path)) return Error{path + ": already exists"};
  {
    store::StoreOptions options;
    options.db_path = path;
    auto opened = store::CorrectionStore::open(options);
    if (!opened) return opened.error();
    std::vector<store::ChangeRequest> adds;
    for (const auto& c : corrections) {
      auto r = store::add_request(c);
      r.client_id = 1;
      r.request_id = adds.size() + 1;
      adds.push_back(std::move(r));
    }
    for (const auto& out : opened.value()->commit(adds)) {
      if (out.status != store::ChangeOutcome::Status::kCommitted) return Error{out.reason};
    }
    if (auto done = opened.value()->checkpoint(); !done) return done.error();
  }
  return undo_migrations(path, version);
}

inline Result<void> write_schema_v1_file(const std::string& path,
                                         const std::vector<core::Correction>& corrections) {
  return write_schema_file(path, corrections, 1);
}

}  // namespace cdemo::store_test
