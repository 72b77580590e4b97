#pragma once
// Floors that the store benches measure in their own run, beside the store's figures:
// a device flush (what any durable acknowledgement waits for) and plain SQLite
// inserts of the store's rows (what its engine adds to).
#include <fcntl.h>
#include <sqlite3.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "cdemo/core/types.hpp"
#include "cdemo/util/statistics.hpp"

namespace cdemo::bench {

// The choice of the n-th benched addition at the ACTION point: shoot and dribble in
// turn, as a teaching session has both. (All of one choice would leave the conflict
// check nothing to read: the index does not look at rows of the query's own choice.)
inline core::Choice taught_choice(std::uint64_t n) {
  return core::Choice{n % 2 == 0 ? core::Action::kShoot : core::Action::kDribble, -1};
}

using cdemo::util::percentile;

// `count` flushes (microseconds each) of one page written into a file in `dir`, as a
// one-row WAL commit does, `idle` apart. Back to back is the store under load; after
// idle time (a teaching session) this VM's disk is several times slower.
inline std::vector<double> flush_times_us(const std::filesystem::path& dir, int count,
                                          std::chrono::microseconds idle) {
  const auto path = dir / ("cdemo_flush_floor_" + std::to_string(getpid()) + ".bin");
  const int fd = ::open(path.c_str(), O_CREAT | O_RDWR | O_TRUNC, 0644);
  if (fd < 0) throw std::runtime_error("cannot create " + path.string());
  std::array<char, 8192> page{};
  constexpr off_t kSpan = 256 * 8192;
  for (off_t off = 0; off < kSpan; off += static_cast<off_t>(page.size())) {
    if (::pwrite(fd, page.data(), page.size(), off) < 0) throw std::runtime_error("pwrite");
  }
  (void)::fsync(fd);
  std::vector<double> times;
  off_t off = 0;
  for (int i = 0; i < count; ++i) {
    if (idle.count() > 0) std::this_thread::sleep_for(idle);
    const auto start = std::chrono::steady_clock::now();
    if (::pwrite(fd, page.data(), page.size(), off) < 0 || ::fdatasync(fd) != 0) {
      ::close(fd);
      throw std::runtime_error("pwrite/fdatasync failed");
    }
    times.push_back(
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start)
            .count());
    off = (off + static_cast<off_t>(page.size())) % kSpan;
  }
  ::close(fd);
  std::filesystem::remove(path);
  return times;
}

// Plain SQLite: per addition one row like the store's version row and one like its
// request row, `batch` additions per transaction, WAL with synchronous=FULL, in the
// file `path` (removed before and after). Rows per second.
inline double sqlite_floor_per_s(const std::filesystem::path& path, std::uint64_t rows,
                                 std::size_t batch) {
  auto remove_all = [&path] {
    for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path.string() + suffix);
  };
  remove_all();
  sqlite3* db = nullptr;
  if (sqlite3_open(path.c_str(), &db) != SQLITE_OK) throw std::runtime_error("sqlite open");
  sqlite3_exec(db,
               "PRAGMA journal_mode=WAL; PRAGMA synchronous=FULL; CREATE TABLE v(revision "
               "INTEGER PRIMARY KEY, correction_id INTEGER, version INTEGER, op INTEGER, point "
               "INTEGER, slot_dist BLOB, goal_flags BLOB, goal_angle REAL, goal_dist REAL, "
               "state_robot INTEGER, state_time_ns INTEGER, action INTEGER, slot INTEGER, "
               "author_robot INTEGER, teacher TEXT, created_ns INTEGER, live INTEGER); CREATE "
               "TABLE r(client_id INTEGER, request_id INTEGER, revision INTEGER, correction_id "
               "INTEGER, conflicts TEXT, PRIMARY KEY(client_id, request_id)) WITHOUT ROWID;",
               nullptr, nullptr, nullptr);
  sqlite3_stmt* insert = nullptr;
  sqlite3_stmt* request = nullptr;
  sqlite3_prepare_v2(db, "INSERT INTO v VALUES(?1,?1,1,0,0,?2,?3,0.5,2.0,1,1,1,-1,1,'soak',1,1)",
                     -1, &insert, nullptr);
  sqlite3_prepare_v2(db, "INSERT INTO r VALUES(?1,?2,?2,?2,'')", -1, &request, nullptr);
  std::vector<float> slots(15, 1.5F);
  std::vector<std::uint8_t> flags(15, 0);
  const auto start = std::chrono::steady_clock::now();
  for (std::uint64_t i = 1; i <= rows;) {
    sqlite3_exec(db, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr);
    for (std::size_t b = 0; b < batch && i <= rows; ++b, ++i) {
      sqlite3_reset(insert);
      sqlite3_bind_int64(insert, 1, static_cast<sqlite3_int64>(i));
      sqlite3_bind_blob(insert, 2, slots.data(), 60, SQLITE_STATIC);
      sqlite3_bind_blob(insert, 3, flags.data(), 15, SQLITE_STATIC);
      sqlite3_step(insert);
      sqlite3_reset(request);
      sqlite3_bind_int64(request, 1, static_cast<sqlite3_int64>(i % 4));
      sqlite3_bind_int64(request, 2, static_cast<sqlite3_int64>(i));
      sqlite3_step(request);
    }
    if (sqlite3_exec(db, "COMMIT", nullptr, nullptr, nullptr) != SQLITE_OK) {
      sqlite3_close(db);
      throw std::runtime_error("sqlite commit failed");
    }
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  sqlite3_finalize(insert);
  sqlite3_finalize(request);
  sqlite3_close(db);
  remove_all();
  return static_cast<double>(rows) / seconds;
}

}  // namespace cdemo::bench
