// A storage error while the store answers a catch-up (issue 26: newest_after threw on
// the commit thread, nothing caught it, std::terminate). The I/O error is injected with
// an SQLite VFS that wraps the default one and fails reads and shared-memory locks
// while a flag is set: the store must answer "retry later", stay up, report itself
// UNHEALTHY, and answer the same client once storage works again.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <atomic>
#include <cstring>

#include "cdemo/store/store.hpp"
#include "cdemo/store_client/store_client.hpp"
#include "cdemo/store_service/service.hpp"
#include "store_fixture.hpp"

namespace cdemo::store_test {
namespace {

std::atomic<bool> g_fail{false};
std::atomic<int> g_failed{0};
sqlite3_vfs* g_real = nullptr;
sqlite3_vfs g_shim;
sqlite3_io_methods g_methods;

// The shim's file: its own header and the real file's methods (the unix VFS uses more
// than one set), then the real VFS's file.
struct ShimFile {
  sqlite3_file base;
  const sqlite3_io_methods* real;
};
sqlite3_file* real_of(sqlite3_file* f) {
  return reinterpret_cast<sqlite3_file*>(reinterpret_cast<ShimFile*>(f) + 1);
}
const sqlite3_io_methods* methods_of(sqlite3_file* f) {
  return reinterpret_cast<ShimFile*>(f)->real;
}

int shim_read(sqlite3_file* f, void* buffer, int amount, sqlite3_int64 offset) {
  if (g_fail.load()) {
    g_failed.fetch_add(1);
    return SQLITE_IOERR_READ;
  }
  return methods_of(f)->xRead(real_of(f), buffer, amount, offset);
}
int shim_shm_lock(sqlite3_file* f, int offset, int n, int flags) {
  // Every read transaction in WAL mode takes a shared read-mark lock first.
  if (g_fail.load() && (flags & SQLITE_SHM_LOCK) != 0) {
    g_failed.fetch_add(1);
    return SQLITE_IOERR_SHMLOCK;
  }
  return methods_of(f)->xShmLock(real_of(f), offset, n, flags);
}

int shim_close(sqlite3_file* f) { return methods_of(f)->xClose(real_of(f)); }
int shim_write(sqlite3_file* f, const void* b, int n, sqlite3_int64 o) {
  return methods_of(f)->xWrite(real_of(f), b, n, o);
}
int shim_truncate(sqlite3_file* f, sqlite3_int64 size) {
  return methods_of(f)->xTruncate(real_of(f), size);
}
int shim_sync(sqlite3_file* f, int flags) { return methods_of(f)->xSync(real_of(f), flags); }
int shim_file_size(sqlite3_file* f, sqlite3_int64* size) {
  return methods_of(f)->xFileSize(real_of(f), size);
}
int shim_lock(sqlite3_file* f, int level) { return methods_of(f)->xLock(real_of(f), level); }
int shim_unlock(sqlite3_file* f, int level) { return methods_of(f)->xUnlock(real_of(f), level); }
int shim_reserved(sqlite3_file* f, int* out) {
  return methods_of(f)->xCheckReservedLock(real_of(f), out);
}
int shim_control(sqlite3_file* f, int op, void* arg) {
  return methods_of(f)->xFileControl(real_of(f), op, arg);
}
int shim_sector(sqlite3_file* f) { return methods_of(f)->xSectorSize(real_of(f)); }
int shim_device(sqlite3_file* f) { return methods_of(f)->xDeviceCharacteristics(real_of(f)); }
int shim_shm_map(sqlite3_file* f, int region, int size, int extend, void volatile** p) {
  return methods_of(f)->xShmMap(real_of(f), region, size, extend, p);
}
void shim_shm_barrier(sqlite3_file* f) { methods_of(f)->xShmBarrier(real_of(f)); }
int shim_shm_unmap(sqlite3_file* f, int del) { return methods_of(f)->xShmUnmap(real_of(f), del); }

int shim_open(sqlite3_vfs*, sqlite3_filename name, sqlite3_file* f, int flags, int* out_flags) {
  const int rc = g_real->xOpen(g_real, name, real_of(f), flags, out_flags);
  if (rc != SQLITE_OK) {
    f->pMethods = nullptr;
    return rc;
  }
  reinterpret_cast<ShimFile*>(f)->real = real_of(f)->pMethods;
  f->pMethods = &g_methods;
  return SQLITE_OK;
}

// Registers the shim as the default VFS: the store opens its database through it.
void install_shim() {
  if (g_real != nullptr) return;
  g_real = sqlite3_vfs_find(nullptr);
  ASSERT_NE(g_real, nullptr);
  g_shim = *g_real;
  g_shim.zName = "cdemo_failing";
  g_shim.szOsFile = static_cast<int>(sizeof(ShimFile)) + g_real->szOsFile;
  g_shim.xOpen = &shim_open;
  std::memset(&g_methods, 0, sizeof g_methods);
  g_methods.iVersion = 2;  // no xFetch/xUnfetch: every page read goes through xRead
  g_methods.xClose = &shim_close;
  g_methods.xRead = &shim_read;
  g_methods.xWrite = &shim_write;
  g_methods.xTruncate = &shim_truncate;
  g_methods.xSync = &shim_sync;
  g_methods.xFileSize = &shim_file_size;
  g_methods.xLock = &shim_lock;
  g_methods.xUnlock = &shim_unlock;
  g_methods.xCheckReservedLock = &shim_reserved;
  g_methods.xFileControl = &shim_control;
  g_methods.xSectorSize = &shim_sector;
  g_methods.xDeviceCharacteristics = &shim_device;
  g_methods.xShmMap = &shim_shm_map;
  g_methods.xShmLock = &shim_shm_lock;
  g_methods.xShmBarrier = &shim_shm_barrier;
  g_methods.xShmUnmap = &shim_shm_unmap;
  ASSERT_EQ(sqlite3_vfs_register(&g_shim, 1), SQLITE_OK);
}

store::ChangeRequest add(std::mt19937_64& rng, const core::DecisionConfig& config, int i) {
  store::ChangeRequest r;
  r.client_id = 7;
  r.request_id = static_cast<std::uint64_t>(i);
  r.incarnation = 1;
  r.op = store::ChangeOp::kAdd;
  r.point = core::DecisionPoint::kAction;
  r.state = random_state(rng, config);
  r.choice = core::Choice{core::Action::kShoot, -1};
  r.teacher = "t";
  return r;
}

TEST(CatchUpStorageError, IsAnsweredRetryLaterAndTheStoreKeepsServing) {
  install_shim();
  test::TempDir dir;
  core::DecisionConfig config;
  std::mt19937_64 rng(5);
  store::StoreOptions options;
  options.db_path = dir.file("c.db");
  options.disk_reserve_bytes = 0;
  auto opened = store::CorrectionStore::open(options);
  ASSERT_TRUE(opened.ok()) << opened.error().message;
  auto& db = *opened.value();
  std::vector<store::ChangeRequest> batch;
  for (int i = 1; i <= 3; ++i) batch.push_back(add(rng, config, i));
  for (const auto& out : db.commit(batch)) {
    ASSERT_EQ(out.status, store::ChangeOutcome::Status::kCommitted) << out.reason;
  }

  dds::Participant store_participant(dds_options(), "catch_up_error_store");
  store_service::ServiceOptions service_options;
  service_options.status_period = std::chrono::milliseconds(200);
  store_service::StoreService service(store_participant, db, service_options);

  g_failed = 0;
  g_fail = true;
  dds::Participant robot(dds_options(), "catch_up_error_robot");
  store_client::LiveSetOptions live_options;
  live_options.catch_up_retry = std::chrono::milliseconds(300);
  store_client::LiveCorrectionSet live(robot, 11, config, "", live_options);
  store_client::StoreStatusMonitor monitor(robot);
  // The catch-up fails on the injected error, is answered, and the store says why.
  ASSERT_TRUE(test::wait_until([&] { return service.counters().storage_errors > 0; }, 15s))
      << "no catch-up reached the store's storage (failed reads " << g_failed << ")";
  EXPECT_GT(g_failed.load(), 0);
  ASSERT_TRUE(test::wait_until(
      [&] { return monitor.reachable() && monitor.health() == "unhealthy"; }, 10s));
  EXPECT_FALSE(monitor.reason().empty());
  // Nothing was read, so nothing up to the store's revision may be taken as known.
  EXPECT_EQ(live.revision(), 0U);
  EXPECT_EQ(live.size(), 0U);

  g_fail = false;
  ASSERT_TRUE(live.wait_for_revision(3, 15s)) << "revision " << live.revision();
  EXPECT_EQ(live.size(), 3U);
  ASSERT_TRUE(test::wait_until([&] { return monitor.health() == "healthy"; }, 10s));
  service.stop();
}

}  // namespace
}  // namespace cdemo::store_test
