// Client TLS to etcd (issue 23): a throwaway CA, server and client certificates made
// with openssl at test time, one etcd member serving clients over TLS with client
// certificates required (--client-cert-auth), and the store (engine and CLI) on it
// with --etcd-ca/--etcd-cert/--etcd-key. A CA that did not sign the server's
// certificate, and a missing client certificate, are refused with a clear error.
#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>

#include "cdemo/store/etcd_store.hpp"
#include "etcd_fixture.hpp"
#include "store_fixture.hpp"

namespace cdemo::store_test {
namespace {

constexpr const char* kOpenssl = "/usr/bin/openssl";

class EtcdTlsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (auto why = etcd_test::etcd_unavailable()) GTEST_SKIP() << *why;
    if (access(kOpenssl, X_OK) != 0) GTEST_SKIP() << "openssl not found (deploy/install-deps.sh)";
    make_certificates();
    if (HasFatalFailure()) return;
    start_member();
  }
  void openssl(std::vector<std::string> args) {
    test::ChildProcess p(kOpenssl, args, dir_.file("openssl" + std::to_string(++runs_)));
    ASSERT_EQ(p.wait(30s), 0) << p.stderr_text();
  }
  // A self-signed CA `name`, and a certificate `leaf` signed by it with `extensions`.
  void make_ca(const std::string& name) {
    openssl({"req", "-x509", "-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:prime256v1", "-nodes",
             "-keyout", file(name + ".key"), "-out", file(name + ".crt"), "-days", "1", "-subj",
             "/CN=" + name});
  }
  void make_leaf(const std::string& ca, const std::string& leaf, const std::string& extensions) {
    std::ofstream(file(leaf + ".ext")) << extensions << "\n";
    openssl({"req", "-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:prime256v1", "-nodes",
             "-keyout", file(leaf + ".key"), "-out", file(leaf + ".csr"), "-subj", "/CN=" + leaf});
    openssl({"x509", "-req", "-in", file(leaf + ".csr"), "-CA", file(ca + ".crt"), "-CAkey",
             file(ca + ".key"), "-CAcreateserial", "-out", file(leaf + ".crt"), "-days", "1",
             "-extfile", file(leaf + ".ext")});
  }
  void make_certificates() {
    make_ca("ca");
    make_ca("other-ca");
    make_leaf("ca", "server",
              "subjectAltName=IP:127.0.0.1,DNS:localhost\nextendedKeyUsage=serverAuth");
    make_leaf("ca", "client", "extendedKeyUsage=clientAuth");
  }
  void start_member() {
    port_ = store::etcd::free_loopback_port();
    const auto peer = "http://127.0.0.1:" + std::to_string(store::etcd::free_loopback_port());
    const auto client = "https://127.0.0.1:" + std::to_string(port_);
    member_ = std::make_unique<test::ChildProcess>(
        CDEMO_ETCD_SERVER,
        std::vector<std::string>{"--name",
                                 "tls",
                                 "--data-dir",
                                 file("etcd"),
                                 "--listen-client-urls",
                                 client,
                                 "--advertise-client-urls",
                                 client,
                                 "--listen-peer-urls",
                                 peer,
                                 "--initial-advertise-peer-urls",
                                 peer,
                                 "--initial-cluster",
                                 "tls=" + peer,
                                 "--cert-file",
                                 file("server.crt"),
                                 "--key-file",
                                 file("server.key"),
                                 "--client-cert-auth",
                                 "--trusted-ca-file",
                                 file("ca.crt"),
                                 "--logger",
                                 "zap",
                                 "--log-level",
                                 "warn"},
        file("etcd-member"));
    ASSERT_TRUE(test::wait_until([&] { return open(tls("ca")).ok(); }, 30s))
        << "etcd with TLS did not answer: " << member_->stderr_text();
  }
  std::string file(const std::string& name) const { return dir_.file(name); }
  std::string endpoint() const { return "127.0.0.1:" + std::to_string(port_); }
  store::EtcdStoreOptions tls(const std::string& ca, bool client_certificate = true) const {
    store::EtcdStoreOptions o;
    o.client.endpoints = {endpoint()};
    o.client.call_timeout = 2000ms;
    o.resolve_timeout = 3000ms;
    o.prefix = "/tls/";
    o.client.ca_file = file(ca + ".crt");
    if (client_certificate) {
      o.client.cert_file = file("client.crt");
      o.client.key_file = file("client.key");
    }
    return o;
  }
  static Result<std::unique_ptr<store::EtcdStore>> open(const store::EtcdStoreOptions& o) {
    return store::EtcdStore::open(o);
  }

  test::TempDir dir_;
  int runs_ = 0;
  int port_ = 0;
  std::unique_ptr<test::ChildProcess> member_;
};

TEST_F(EtcdTlsTest, TheStoreWorksOverClientTlsWithItsCertificate) {
  auto opened = open(tls("ca"));
  ASSERT_TRUE(opened.ok()) << opened.error().message;
  std::mt19937_64 rng(31);
  store::ChangeRequest r;
  r.client_id = 1;
  r.incarnation = 32;
  r.request_id = 1;
  r.point = core::DecisionPoint::kAction;
  r.state = random_state(rng, core::DecisionConfig{});
  r.choice = core::Choice{core::Action::kShoot, -1};
  r.teacher = "t";
  const auto out = opened.value()->commit({r});
  ASSERT_EQ(out[0].status, store::ChangeOutcome::Status::kCommitted) << out[0].reason;
  // The command line with the TLS options.
  const auto tls_args =
      std::vector<std::string>{"--backend",        "etcd",          "--etcd-endpoints",
                               endpoint(),         "--etcd-prefix", "/tls/",
                               "--etcd-ca",        file("ca.crt"),  "--etcd-cert",
                               file("client.crt"), "--etcd-key",    file("client.key")};
  auto with = [&](std::vector<std::string> args) {
    args.insert(args.end(), tls_args.begin(), tls_args.end());
    return run_store_command(dir_, args, "cli" + std::to_string(++runs_));
  };
  const auto checked = with({"check"});
  EXPECT_EQ(checked.exit_code, 0) << checked.out << checked.err;
  EXPECT_NE(checked.out.find("ok, revision 1"), std::string::npos) << checked.out;
  const auto status = with({"status", "--timeout", "0.3"});
  EXPECT_NE(status.out.find("quorum answers"), std::string::npos) << status.out;
}

// Seen failing with the hint added only to errors that name TLS: a refused client
// certificate (TLS 1.3 ends the connection after the client's half of the handshake)
// came as a bare "Deadline Exceeded", nothing about certificates.
TEST_F(EtcdTlsTest, AWrongCaOrNoClientCertificateIsRefusedWithAClearError) {
  const auto wrong = open(tls("other-ca"));
  ASSERT_FALSE(wrong.ok());
  EXPECT_NE(wrong.error().message.find("TLS"), std::string::npos) << wrong.error().message;
  EXPECT_NE(wrong.error().message.find(endpoint()), std::string::npos) << wrong.error().message;
  const auto no_certificate = open(tls("ca", false));
  ASSERT_FALSE(no_certificate.ok());
  EXPECT_NE(no_certificate.error().message.find("TLS"), std::string::npos)
      << no_certificate.error().message;
  // And from the command line: a non-zero exit naming the problem.
  const auto cli = run_store_command(
      dir_,
      {"check", "--backend", "etcd", "--etcd-endpoints", endpoint(), "--etcd-prefix", "/tls/",
       "--etcd-ca", file("other-ca.crt"), "--etcd-cert", file("client.crt"), "--etcd-key",
       file("client.key"), "--etcd-timeout-ms", "2000"},
      "cli-wrong-ca");
  EXPECT_NE(cli.exit_code, 0);
  EXPECT_NE((cli.out + cli.err).find("TLS"), std::string::npos) << cli.out << cli.err;
}

}  // namespace
}  // namespace cdemo::store_test
