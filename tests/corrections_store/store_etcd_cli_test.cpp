// corrections_store's subcommands with --backend etcd on a real etcd member, and
// `migrate` between the SQLite file and etcd in both directions.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <random>
#include <sstream>

#include "cdemo/formats/json_formats.hpp"
#include "etcd_fixture.hpp"
#include "store_fixture.hpp"

namespace cdemo::store_test {
namespace {

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class EtcdCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (auto why = etcd_test::etcd_unavailable()) GTEST_SKIP() << *why;
    cluster_ = std::make_unique<etcd_test::EtcdCluster>(dir_, etcd_test::EtcdCluster::Options{});
    ASSERT_TRUE(cluster_->wait_ready());
  }
  CommandResult sqlite(std::vector<std::string> args, const std::string& db) {
    args.insert(args.end(), {"--db", db, "--probe-ms", "0"});
    return run_store_command(dir_, args, "cli" + std::to_string(++runs_));
  }
  CommandResult etcd(std::vector<std::string> args, const std::string& prefix = "/team-a/") {
    args.insert(args.end(), {"--backend", "etcd", "--etcd-endpoints", cluster_->endpoints_text(),
                             "--etcd-prefix", prefix});
    return run_store_command(dir_, args, "cli" + std::to_string(++runs_));
  }
  formats::CorrectionsFile sample_file(int count) {
    formats::CorrectionsFile file;
    for (int i = 1; i <= count; ++i) {
      core::Correction c;
      c.id = static_cast<std::uint64_t>(i);
      c.point = i % 2 == 0 ? core::DecisionPoint::kAction : core::DecisionPoint::kDribbleDirection;
      c.state = random_state(rng_, config_);
      c.choice = c.point == core::DecisionPoint::kAction
                     ? core::Choice{core::Action::kShoot, -1}
                     : core::Choice{core::Action::kDribble, i % 15};
      c.teacher = "t" + std::to_string(i);
      c.author_robot = static_cast<std::uint32_t>(i);
      file.corrections.push_back(c);
    }
    return file;
  }

  test::TempDir dir_;
  std::unique_ptr<etcd_test::EtcdCluster> cluster_;
  core::DecisionConfig config_;
  std::mt19937_64 rng_{5};
  int runs_ = 0;
};

// Every read subcommand gives the same answer on both engines after a migrate, and the
// exports are equal files; writes work on etcd; and back into a new file, equal again.
TEST_F(EtcdCliTest, MigrateKeepsEverythingAndEverySubcommandAgreesOnBothEngines) {
  const auto db = dir_.file("c.db");
  const auto in = dir_.file("in.json");
  ASSERT_TRUE(formats::write_corrections_file(in, sample_file(8)).ok());
  ASSERT_EQ(sqlite({"import", in, "--create"}, db).exit_code, 0);
  ASSERT_EQ(sqlite({"retract", "2"}, db).exit_code, 0);
  ASSERT_EQ(sqlite({"revert", "5"}, db).exit_code, 0);
  auto migrated = etcd({"migrate", "--to", "etcd", "--db", db});
  ASSERT_EQ(migrated.exit_code, 0) << migrated.err;
  for (const std::vector<std::string>& args :
       std::vector<std::vector<std::string>>{{"list"},
                                             {"list", "--as-of", "4"},
                                             {"list", "--json"},
                                             {"show", "2"},
                                             {"show", "7"},
                                             {"diff", "3", "10"}}) {
    const auto a = sqlite(args, db);
    const auto b = etcd(args);
    EXPECT_EQ(a.exit_code, 0) << a.err;
    EXPECT_EQ(b.exit_code, 0) << b.err;
    EXPECT_EQ(a.out, b.out) << args.front();
    EXPECT_GT(std::count(b.out.begin(), b.out.end(), '\n'), 1) << b.out;
  }
  ASSERT_EQ(sqlite({"export", dir_.file("a.json")}, db).exit_code, 0);
  ASSERT_EQ(etcd({"export", dir_.file("b.json")}).exit_code, 0);
  EXPECT_EQ(read_bytes(dir_.file("a.json")), read_bytes(dir_.file("b.json")));
  EXPECT_GT(read_bytes(dir_.file("b.json")).size(), 1000U);
  const auto stats = etcd({"stats"});
  EXPECT_EQ(stats.exit_code, 0) << stats.err;
  const auto sqlite_stats = sqlite({"stats"}, db);
  // The same up to the sizes (the file's and the WAL's against etcd's backend).
  EXPECT_EQ(stats.out.substr(0, stats.out.find("file bytes")),
            sqlite_stats.out.substr(0, sqlite_stats.out.find("file bytes")));
  const auto checked = etcd({"check"});
  EXPECT_EQ(checked.exit_code, 0) << checked.out << checked.err;
  EXPECT_NE(checked.out.find("ok, revision"), std::string::npos);
  // Writes on etcd.
  const auto more = dir_.file("more.json");
  ASSERT_TRUE(formats::write_corrections_file(more, sample_file(3)).ok());
  auto imported = etcd({"import", more});
  ASSERT_EQ(imported.exit_code, 0) << imported.err;
  ASSERT_EQ(etcd({"retract", "9"}).exit_code, 0);
  auto reverted = etcd({"revert", "12"});
  ASSERT_EQ(reverted.exit_code, 0) << reverted.out << reverted.err;
  EXPECT_EQ(etcd({"check"}).exit_code, 0);
  // And back into a new file.
  const auto back = dir_.file("back.db");
  auto returned = etcd({"migrate", "--to", "sqlite", "--db", back});
  ASSERT_EQ(returned.exit_code, 0) << returned.err;
  ASSERT_EQ(etcd({"export", dir_.file("c.json")}).exit_code, 0);
  ASSERT_EQ(sqlite({"export", dir_.file("d.json")}, back).exit_code, 0);
  EXPECT_EQ(read_bytes(dir_.file("c.json")), read_bytes(dir_.file("d.json")));
  EXPECT_EQ(sqlite({"check"}, back).exit_code, 0);
  EXPECT_EQ(etcd({"show", "9"}).out, sqlite({"show", "9"}, back).out);
}

TEST_F(EtcdCliTest, StatusNamesTheEngineEndpointsAndQuorum) {
  ASSERT_EQ(etcd({"import",
                  [&] {
                    const auto in = dir_.file("in.json");
                    EXPECT_TRUE(formats::write_corrections_file(in, sample_file(2)).ok());
                    return in;
                  }(),
                  "--create"})
                .exit_code,
            0);
  const auto status = etcd({"status", "--timeout", "0.5"});
  EXPECT_NE(status.out.find("engine etcd, endpoints " + cluster_->endpoints_text()),
            std::string::npos)
      << status.out;
  EXPECT_NE(status.out.find("quorum answers"), std::string::npos) << status.out;
  EXPECT_NE(status.out.find("revision 2, 2 live"), std::string::npos) << status.out;
  // No gateway serves DDS here: 2 (unreachable), as for SQLite.
  EXPECT_EQ(status.exit_code, 2) << status.out;
  // A prefix with no store, and a cluster that does not answer: said, exit non-zero.
  EXPECT_NE(etcd({"list"}, "/nobody/").exit_code, 0);
  cluster_->kill(0);
  const auto down = etcd({"status", "--timeout", "0.5", "--etcd-timeout-ms", "500"});
  EXPECT_NE(down.out.find("does NOT answer"), std::string::npos) << down.out;
  EXPECT_NE(down.exit_code, 0);
}

// etcd user authentication: with auth enabled, the store works with --etcd-user and
// --etcd-password-file, and without them it says why and stores nothing.
TEST_F(EtcdCliTest, UserAuthenticationWorksAndItsAbsenceIsAClearError) {
  const std::string etcdctl = "/usr/bin/etcdctl";
  if (access(etcdctl.c_str(), X_OK) != 0) GTEST_SKIP() << "etcdctl not found (etcd-client)";
  auto ctl = [&](std::vector<std::string> args) {
    args.insert(args.begin(), {"--endpoints", cluster_->endpoints_text()});
    test::ChildProcess p(etcdctl, args, dir_.file("etcdctl" + std::to_string(++runs_)));
    const int code = p.wait(30s);
    EXPECT_EQ(code, 0) << p.stderr_text();
    return code;
  };
  ASSERT_EQ(ctl({"user", "add", "root:root-secret"}), 0);
  ASSERT_EQ(ctl({"user", "grant-role", "root", "root"}), 0);
  ASSERT_EQ(ctl({"user", "add", "store:store-secret"}), 0);
  ASSERT_EQ(ctl({"role", "add", "store"}), 0);
  ASSERT_EQ(ctl({"role", "grant-permission", "store", "--prefix=true", "readwrite", "/team-a/"}),
            0);
  ASSERT_EQ(ctl({"user", "grant-role", "store", "store"}), 0);
  ASSERT_EQ(ctl({"auth", "enable"}), 0);
  const auto password = dir_.file("password");
  std::ofstream(password) << "store-secret\n";
  const auto in = dir_.file("in.json");
  ASSERT_TRUE(formats::write_corrections_file(in, sample_file(2)).ok());
  const auto refused = etcd({"import", in, "--create"});
  EXPECT_NE(refused.exit_code, 0);
  EXPECT_NE((refused.out + refused.err).find("etcd"), std::string::npos) << refused.err;
  const auto with_user =
      etcd({"import", in, "--create", "--etcd-user", "store", "--etcd-password-file", password});
  EXPECT_EQ(with_user.exit_code, 0) << with_user.out << with_user.err;
  const auto checked = etcd({"check", "--etcd-user", "store", "--etcd-password-file", password});
  EXPECT_EQ(checked.exit_code, 0) << checked.out << checked.err;
  EXPECT_NE(checked.out.find("ok, revision 2"), std::string::npos) << checked.out;
  // Outside its prefix the user may not write: refused with etcd's reason.
  const auto other = etcd({"import", in, "--create", "--etcd-user", "store",
                           "--etcd-password-file", password},
                          "/team-b/");
  EXPECT_NE(other.exit_code, 0);
  EXPECT_NE((other.out + other.err).find("permission denied"), std::string::npos)
      << other.out << other.err;
}

}  // namespace
}  // namespace cdemo::store_test
