// A PKI made in a temporary directory passes the checks; each kind of
// damage is one line naming the file.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "security/check.h"
#include "security/pki.h"

namespace rockex::security {
namespace {
namespace fs = std::filesystem;

class Pki : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("rockex-pki-test-" + std::to_string(::getpid()));
    fs::remove_all(root_);
    dir_ = root_ / "pki";
    PkiOptions o;
    o.out = dir_;
    o.rigs = {"rig1", "rig2"};
    o.domains = {4, 4};
    made_ = InitPki(o);
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }
  static std::string Check(const fs::path& dir, const std::string& id, int domain = 4) {
    return CheckIdentity(dir, id, FilesOf(dir, id), domain);
  }
  // A copy of the PKI to damage.
  static fs::path Copy(const std::string& name) {
    const fs::path d = root_ / name;
    fs::remove_all(d);
    fs::copy(dir_, d, fs::copy_options::recursive);
    return d;
  }
  static fs::path root_, dir_;
  static std::vector<std::string> made_;
};
fs::path Pki::root_, Pki::dir_;
std::vector<std::string> Pki::made_;

TEST_F(Pki, EveryIdentityChecksAndKeysArePrivate) {
  EXPECT_EQ(made_.size(), 2u * 6u + 5u);  // six per rig; model server, operator, collector, observer, bench
  for (const auto& id : made_) EXPECT_EQ(Check(dir_, id), "") << id;
  struct stat st {};
  ASSERT_EQ(::stat(FilesOf(dir_, "rig1/optimizer").private_key.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  ASSERT_EQ(::stat((dir_ / "ca").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0700u);
  EXPECT_THROW(InitPki({dir_, {"rig1"}, {4, 4}}), std::runtime_error);  // never over an existing PKI
}

TEST_F(Pki, WrongDomainNamesTheGovernance) {
  const std::string e = Check(dir_, "rig1/optimizer", 9);
  EXPECT_NE(e.find("governance " + (dir_ / "governance.p7s").string() + " covers domain 4, not domain 9"),
            std::string::npos)
      << e;
}

TEST_F(Pki, AnEditedPermissionsDocumentIsRefused) {
  const fs::path d = Copy("edited");
  const fs::path p7s = FilesOf(d, "rig1/optimizer").permissions;
  std::ifstream in(p7s);
  std::string text((std::istreambuf_iterator<char>(in)), {});
  text.replace(text.find("rig/rig1"), 8, "rig/rig2");
  std::ofstream(p7s) << text;
  const std::string e = Check(d, "rig1/optimizer");
  EXPECT_NE(e.find("permissions " + p7s.string() + " does not verify"), std::string::npos) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos) << e;
}

TEST_F(Pki, AnotherIdentitysPermissionsAreAWrongSubject) {
  const fs::path d = Copy("subject");
  fs::copy_file(FilesOf(d, "rig2/optimizer").permissions, FilesOf(d, "rig1/optimizer").permissions,
                fs::copy_options::overwrite_existing);
  const std::string e = Check(d, "rig1/optimizer");
  EXPECT_NE(e.find("are for subject 'CN=rig2.optimizer,O=rockex' but certificate"), std::string::npos) << e;
}

TEST_F(Pki, AnExpiredCertificateAndAnOpenKeyAreNamed) {
  const fs::path d = Copy("expired");
  Reissue(d, "rig1/optimizer", 1, -3);
  const std::string e = Check(d, "rig1/optimizer");
  EXPECT_NE(e.find("certificate " + FilesOf(d, "rig1/optimizer").certificate.string() + " expired on"),
            std::string::npos)
      << e;
  EXPECT_EQ(Check(d, "rig1/estimator"), "");  // the rest of the rig is untouched
  ::chmod(FilesOf(d, "rig1/estimator").private_key.c_str(), 0644);
  EXPECT_NE(Check(d, "rig1/estimator").find("is readable by others (mode 644); fix: chmod 600"), std::string::npos);
}

TEST_F(Pki, RotatingARigReissuesOnlyItsIdentities) {
  const fs::path d = Copy("rotate");
  const std::string before = [&] {
    std::ifstream f(FilesOf(d, "rig2/optimizer").certificate);
    return std::string((std::istreambuf_iterator<char>(f)), {});
  }();
  const auto done = Reissue(d, "rig1", 30);
  EXPECT_EQ(done.size(), 6u);
  for (const auto& id : done) {
    EXPECT_EQ(id.rfind("rig1/", 0), 0u) << id;
    EXPECT_EQ(Check(d, id), "") << id;
  }
  std::ifstream f(FilesOf(d, "rig2/optimizer").certificate);
  EXPECT_EQ(std::string((std::istreambuf_iterator<char>(f)), {}), before);
  EXPECT_THROW(Reissue(d, "rig9", 30), std::runtime_error);
}

// `revoke` lists the identity's current certificate in the CA-signed
// revocation list: that identity is then refused with one line naming the
// list and the fix, the others still check, revoking again adds nothing,
// and a rotation (a new certificate) checks again. A list that is not the
// identity CA's is refused as well.
TEST_F(Pki, ARevokedCertificateIsNamedUntilRotated) {
  const fs::path d = Copy("revoke");
  ASSERT_TRUE(fs::is_regular_file(FilesOf(d, "rig1/optimizer").crl));  // init makes an empty list
  EXPECT_EQ(Check(d, "rig1/optimizer"), "");
  EXPECT_EQ(Revoke(d, "rig1/optimizer"), std::vector<std::string>{"rig1/optimizer"});
  const std::string why = Check(d, "rig1/optimizer");
  EXPECT_NE(why.find("rig1.optimizer/identity.pem was revoked on "), std::string::npos) << why;
  EXPECT_NE(why.find("identity_ca.crl.pem"), std::string::npos) << why;
  EXPECT_NE(why.find("fix: `rockex security rotate --out " + d.string() + " --identity rig1/optimizer`"),
            std::string::npos)
      << why;
  EXPECT_EQ(why.find('\n'), std::string::npos) << why;
  for (const std::string id : {"rig1/arm_driver", "rig2/optimizer", "operator"}) EXPECT_EQ(Check(d, id), "") << id;
  EXPECT_TRUE(Revoke(d, "rig1/optimizer").empty());
  EXPECT_THROW(Revoke(d, "rig9"), std::runtime_error);
  Reissue(d, "rig1/optimizer", 30);
  EXPECT_EQ(Check(d, "rig1/optimizer"), "");
  // Another PKI's list (signed by another identity CA).
  const fs::path other = root_ / "other";
  fs::remove_all(other);
  PkiOptions o;
  o.out = other;
  o.rigs = {"rig1"};
  o.domains = {4, 4};
  InitPki(o);
  fs::copy_file(other / "identity_ca.crl.pem", d / "identity_ca.crl.pem", fs::copy_options::overwrite_existing);
  const std::string foreign = Check(d, "rig1/arm_driver");
  EXPECT_NE(foreign.find("is not signed by the identity CA"), std::string::npos) << foreign;
  std::ofstream(d / "identity_ca.crl.pem") << "not a list\n";
  EXPECT_NE(Check(d, "rig1/arm_driver").find("is not a PEM certificate revocation list"), std::string::npos);
}

}  // namespace
}  // namespace rockex::security
