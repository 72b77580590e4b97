#pragma once

#include <sqlite3.h>

#include <filesystem>
#include <string>
#include <vector>

#include "cdemo/core/result.hpp"
#include "cdemo/core/types.hpp"
#include "cdemo/store/store.hpp"

// For migration tests: a schema-1 file (the first released layout), made by adding the
// corrections through the engine and then undoing its 1 -> 2 and 2 -> 3 migrations
// (store.cpp: kMigrateV1ToV2, kMigrateV2ToV3, the counters in meta). Fails if the file exists.
namespace cdemo::store_test {

inline Result<void> write_schema_v1_file(const std::string& path,
                                         const std::vector<core::Correction>& corrections) {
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
  sqlite3* db = nullptr;
  Result<void> result = ok_result();
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr) != SQLITE_OK ||
      sqlite3_exec(db,
                   "BEGIN; DROP TABLE conflicts; DELETE FROM meta WHERE key LIKE 'count_%'; "
                   "DROP INDEX versions_by_correction; "
                   "ALTER TABLE requests DROP COLUMN conflicts; PRAGMA user_version = 1; COMMIT",
                   nullptr, nullptr, nullptr) != SQLITE_OK) {
    result = Error{path + ": " + sqlite3_errmsg(db)};
  }
  sqlite3_close_v2(db);
  return result;
}

}  // namespace cdemo::store_test
