// Where tnr finds its configuration without --config (tools/tnr/config_dir.hpp): $TNR_CONFIG_DIR,
// then /etc/tnr when it holds hdl32e.yaml, then the source tree's config/. Real folders; the
// variable set, empty and unset.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "package_support.hpp"
#include "test_support.hpp"
#include "tnr/config_dir.hpp"

namespace {

namespace fs = std::filesystem;
using tnr::test::ScopedEnv;
using tnr::test::shell_quote;
using tnr::test::TempDir;
using tnr::tools::ConfigSearch;
using tnr::tools::find_config_dir;

// A stand-in for /etc/tnr and one for the build tree's config/, both complete.
struct Folders {
  TempDir root;
  ConfigSearch search{root / "etc-tnr", root / "build-config"};
  Folders() {
    for (const fs::path& d : {search.system_dir, search.build_dir}) {
      fs::create_directories(d);
      tnr::test::write_text(d / "hdl32e.yaml", "# a stand-in\n");
    }
  }
};

TEST(ConfigLookup, TheVariableWinsOverEtcTnrAndTheBuildTree) {
  Folders f;
  ScopedEnv env("TNR_CONFIG_DIR", (f.root / "mine").string());
  EXPECT_EQ(find_config_dir(f.search), f.root / "mine");
}

TEST(ConfigLookup, TheVariableIsTakenAsGivenEvenWithoutHdl32e) {
  // An explicit choice: a file missing there must be an error naming it, not another folder's file.
  Folders f;
  fs::create_directories(f.root / "empty");
  ScopedEnv env("TNR_CONFIG_DIR", (f.root / "empty").string());
  EXPECT_EQ(find_config_dir(f.search), f.root / "empty");
}

TEST(ConfigLookup, EtcTnrWinsOverTheBuildTreeWhenItHoldsHdl32e) {
  Folders f;
  ScopedEnv env("TNR_CONFIG_DIR", std::nullopt);
  EXPECT_EQ(find_config_dir(f.search), f.search.system_dir);
}

TEST(ConfigLookup, AnEmptyVariableCountsAsUnset) {
  Folders f;
  ScopedEnv env("TNR_CONFIG_DIR", "");
  EXPECT_EQ(find_config_dir(f.search), f.search.system_dir);
}

TEST(ConfigLookup, AHalfPresentEtcTnrDoesNotWin) {
  // Say an operator wrote /etc/tnr/tnr.env by hand, or the YAML files were removed.
  Folders f;
  fs::remove(f.search.system_dir / "hdl32e.yaml");
  tnr::test::write_text(f.search.system_dir / "tnr.env", "TNR_LIDAR=udp://192.168.1.201:2368\n");
  tnr::test::write_text(f.search.system_dir / "icp.yaml", "# a stand-in\n");
  ScopedEnv env("TNR_CONFIG_DIR", std::nullopt);
  EXPECT_EQ(find_config_dir(f.search), f.search.build_dir);
}

TEST(ConfigLookup, AMissingEtcTnrFallsBackToTheBuildTree) {
  Folders f;
  fs::remove_all(f.search.system_dir);
  ScopedEnv env("TNR_CONFIG_DIR", std::nullopt);
  EXPECT_EQ(find_config_dir(f.search), f.search.build_dir);
}

TEST(ConfigLookup, ADirectoryNamedHdl32eDoesNotMakeEtcTnrCount) {
  Folders f;
  fs::remove(f.search.system_dir / "hdl32e.yaml");
  fs::create_directories(f.search.system_dir / "hdl32e.yaml");
  ScopedEnv env("TNR_CONFIG_DIR", std::nullopt);
  EXPECT_EQ(find_config_dir(f.search), f.search.build_dir);
}

TEST(ConfigLookup, TheBuildTreeIsTheLastFallbackEvenWhenAbsent) {
  // Nothing counts: the compiled-in folder, so an error names the file where a developer's is.
  Folders f;
  fs::remove_all(f.search.system_dir);
  fs::remove_all(f.search.build_dir);
  ScopedEnv env("TNR_CONFIG_DIR", std::nullopt);
  EXPECT_EQ(find_config_dir(f.search), f.search.build_dir);
}

TEST(ConfigLookup, TheCompiledInFoldersAreEtcTnrThenThisSourceTreesConfig) {
  const ConfigSearch s = tnr::tools::installed_config_search();
  EXPECT_EQ(s.system_dir, fs::path(TNR_SYSTEM_CONFIG_DIR));
  EXPECT_EQ(s.system_dir, fs::path("/etc/tnr"));
  EXPECT_EQ(s.build_dir, fs::path(tnr::test::config_dir()));
}

TEST(ConfigLookup, TheTestsRunWithTheSourceTreesConfig) {
  // support/test_environment.cpp: so an /etc/tnr on this machine cannot change the suite.
  const char* v = std::getenv("TNR_CONFIG_DIR");
  ASSERT_NE(v, nullptr);
  EXPECT_EQ(fs::path(v), fs::path(tnr::test::config_dir()));
  EXPECT_EQ(find_config_dir(), fs::path(tnr::test::config_dir()));
}

TEST(ConfigLookup, TnrsCommandsReadTheFolderTheVariableNames) {
  // decode (cli_support's rule) and a pcap:// cloud of icp (cloud_files' copy of it, once) both
  // look for hdl32e.yaml in the folder named, and say so when it is not there.
  TempDir dir;
  fs::copy_file(fs::path(tnr::test::config_dir()) / "icp.yaml", dir / "icp.yaml");
  const std::string env = "env TNR_CONFIG_DIR=" + shell_quote(dir.path().string()) + " ";
  const std::string pcap = tnr::test::monterey_pcap().string();
  const auto decode = tnr::test::run_shell(env + tnr::test::quoted_tnr_path() + " decode " + shell_quote(pcap) + " --out " +
                                           shell_quote((dir / "scans").string()));
  EXPECT_EQ(decode.exit_code, 2) << decode.err;
  EXPECT_NE(decode.err.find((dir / "hdl32e.yaml").string()), std::string::npos) << decode.err;
  const auto icp = tnr::test::run_shell(env + tnr::test::quoted_tnr_path() + " icp --source " + shell_quote("pcap://" + pcap + "#1") +
                                        " --target " + shell_quote("pcap://" + pcap + "#2"));
  EXPECT_NE(icp.exit_code, 0);
  EXPECT_NE(icp.err.find((dir / "hdl32e.yaml").string()), std::string::npos) << icp.err;
}

}  // namespace
