// The Debian package that CPack makes of this build tree (cmake/Packaging.cmake): its name,
// control fields, conffiles and contents as dpkg-deb reads them; unpacked into a temporary root,
// its tnr runs from there on its own /etc/tnr; and lintian finds no error in it.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <iostream>
#include <map>
#include <memory>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include "package_support.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using tnr::test::run_shell;
using tnr::test::shell_quote;
using tnr::test::TempDir;

std::set<std::string> lines_of(const std::string& text) {
  std::set<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) out.insert(line);
  return out;
}

// The package is read and unpacked once per test process (each ctest test is one): the one
// ctest's Package.Build made, or one built now when the binary is run by hand (~10 s).
class Package : public ::testing::Test {
 protected:
  struct Built {
    TempDir dir;
    tnr::test::BuiltDeb deb;
    std::string info, contents;          // dpkg-deb -I, dpkg-deb -c
    std::set<std::string> files;         // the paths in the data part, "./usr/bin/tnr"
    fs::path control = dir / "control";  // dpkg-deb -e: conffiles, maintainer scripts
    fs::path root = dir / "root";        // dpkg -x
    std::string error;
  };

  static void SetUpTestSuite() {
    built_ = std::make_unique<Built>();
    Built& b = *built_;
    b.deb = tnr::test::package_for_tests(b.dir / "out");
    if (!b.deb.error.empty()) return void(b.error = b.deb.error);
    const std::string deb = shell_quote(b.deb.file.string());
    const auto info = run_shell("dpkg-deb -I " + deb);
    const auto contents = run_shell("dpkg-deb -c " + deb);
    const auto control = run_shell("dpkg-deb -e " + deb + " " + shell_quote(b.control.string()));
    const auto unpack = run_shell("dpkg -x " + deb + " " + shell_quote(b.root.string()));
    for (const auto* r : {&info, &contents, &control, &unpack})
      if (r->exit_code != 0) return void(b.error = "dpkg-deb failed: " + r->err);
    b.info = info.out;
    b.contents = contents.out;
    // "-rwxr-xr-x root/root 123 2026-12-18 10:00 ./usr/bin/tnr": the path is the last field.
    std::istringstream in(b.contents);
    for (std::string line; std::getline(in, line);) b.files.insert(line.substr(line.rfind(' ') + 1));
  }
  static void TearDownTestSuite() { built_.reset(); }
  void SetUp() override { ASSERT_TRUE(built_->error.empty()) << built_->error; }

  static Built& b() { return *built_; }
  // A field of the control file as dpkg-deb -I prints it (" Depends: ...").
  static std::string field(const std::string& name) {
    std::smatch m;
    const std::regex re("\n " + name + ": ([^\n]*)");
    return std::regex_search(b().info, m, re) ? m[1].str() : std::string();
  }

 private:
  static inline std::unique_ptr<Built> built_;
};

TEST_F(Package, IsNamedTnrVersionArchDeb) {
  const auto arch = run_shell("dpkg --print-architecture");
  ASSERT_EQ(arch.exit_code, 0);
  const std::string a = arch.out.substr(0, arch.out.find('\n'));
  EXPECT_EQ(b().deb.file.filename().string(), "tnr_" TNR_DEB_VERSION "_" + a + ".deb");
  EXPECT_EQ(field("Package"), "tnr");
  EXPECT_EQ(field("Version"), TNR_DEB_VERSION);
  EXPECT_EQ(field("Architecture"), a);
}

TEST_F(Package, DependsOnTheLibrariesTnrLinksAndOnAdduser) {
  // dpkg-shlibdeps' part: the packages of the shared libraries in tnr's NEEDED entries.
  const std::string depends = field("Depends");
  ASSERT_FALSE(depends.empty()) << b().info;
  for (const char* package : {"libc6", "libstdc++6", "libyaml-cpp", "libsqlite3-0", "libpcap0.8", "libtbb", "libpng16-16", "adduser"})
    EXPECT_NE(depends.find(package), std::string::npos) << package << " not in Depends: " << depends;
}

TEST_F(Package, EveryFileInEtcIsAConffileAndEveryShippedYamlAndModelIsThere) {
  std::set<std::string> in_etc;
  for (const std::string& f : b().files)
    if (f.rfind("./etc/", 0) == 0 && f.back() != '/') in_etc.insert(f.substr(1));
  const std::set<std::string> conffiles = lines_of(tnr::test::read_text(b().control / "conffiles"));
  EXPECT_EQ(conffiles, in_etc);
  // All of config/*.yaml, the envelope model (config/*.json) and config/worlds/*.yaml, and the services' sources.
  std::set<std::string> expected{"/etc/tnr/tnr.env"};
  for (const char* sub : {"", "worlds"})
    for (const auto& e : fs::directory_iterator(fs::path(tnr::test::config_dir()) / sub))
      if (e.path().extension() == ".yaml" || e.path().extension() == ".json")
        expected.insert((fs::path("/etc/tnr") / sub / e.path().filename()).lexically_normal().string());
  EXPECT_EQ(in_etc, expected);
  EXPECT_GE(expected.size(), 13u);  // 7 files, 5 worlds, tnr.env
}

TEST_F(Package, ShipsTheBinaryUnitsSysctlManPageAndDocs) {
  for (const char* f : {"./usr/bin/tnr", "." TNR_SYSTEMD_UNIT_DIR "/tnr-repeat@.service", "." TNR_SYSTEMD_UNIT_DIR "/tnr-teach.service",
                        "./usr/lib/sysctl.d/60-tnr.conf", "./usr/lib/tmpfiles.d/tnr.conf", "./usr/share/man/man1/tnr.1.gz",
                        "./usr/share/doc/tnr/copyright", "./usr/share/doc/tnr/changelog.Debian.gz", "./usr/share/doc/tnr/README.md",
                        "./usr/share/doc/tnr/deploy.md", "./usr/share/lintian/overrides/tnr"})
    EXPECT_EQ(b().files.count(f), 1u) << f << " not in the package:\n" << b().contents;
  EXPECT_TRUE(std::regex_search(b().contents, std::regex("-rwxr-xr-x root/root [^\n]* \\./usr/bin/tnr\n"))) << b().contents;
  // Stripped (CPACK_STRIP_FILES): no symbol table left.
  const auto syms = run_shell("readelf -S " + shell_quote((b().root / "usr/bin/tnr").string()));
  EXPECT_EQ(syms.out.find(".symtab"), std::string::npos);
}

TEST_F(Package, TheSysctlRaisesRmemMaxToAtLeastTheLidarReceiveBuffer) {
  std::smatch m;
  const std::string sysctl = tnr::test::read_text(b().root / "usr/lib/sysctl.d/60-tnr.conf");
  ASSERT_TRUE(std::regex_search(sysctl, m, std::regex("\nnet\\.core\\.rmem_max = ([0-9]+)\n"))) << sysctl;
  const long long rmem_max = std::stoll(m[1]);
  const std::string lidar = tnr::test::read_text(b().root / "etc/tnr/hdl32e.yaml");
  ASSERT_TRUE(std::regex_search(lidar, m, std::regex("\n +receive_buffer_bytes: ([0-9]+)"))) << lidar;
  EXPECT_GE(rmem_max, std::stoll(m[1]));
}

TEST_F(Package, TheMaintainerScriptsAreExecutableShellThatParses) {
  for (const char* script : {"postinst", "prerm", "postrm"}) {
    const fs::path f = b().control / script;
    ASSERT_TRUE(fs::exists(f)) << script;
    EXPECT_EQ(fs::status(f).permissions() & fs::perms::all, fs::perms(0755)) << script;
    const auto r = run_shell("sh -n " + shell_quote(f.string()));
    EXPECT_EQ(r.exit_code, 0) << script << ": " << r.err;
  }
  const std::string postinst = tnr::test::read_text(b().control / "postinst");
  EXPECT_NE(postinst.find("adduser --system --group"), std::string::npos);
  EXPECT_NE(postinst.find("/var/lib/tnr/maps"), std::string::npos);
  EXPECT_NE(postinst.find("/usr/lib/sysctl.d/60-tnr.conf"), std::string::npos);
  EXPECT_NE(postinst.find("/usr/lib/tmpfiles.d/tnr.conf"), std::string::npos);
}

TEST_F(Package, ItsTnrRunsFromTheUnpackedRootOnItsOwnEtcTnr) {
  // Help, a decode, and a short sim + teach with TNR_CONFIG_DIR = the package's etc/tnr.
  const std::string tnr = "env TNR_CONFIG_DIR=" + shell_quote((b().root / "etc/tnr").string()) + " " +
                          shell_quote((b().root / "usr/bin/tnr").string());
  TempDir work;
  const auto help = run_shell(tnr + " --help");
  ASSERT_EQ(help.exit_code, 0) << help.err;
  EXPECT_NE(help.out.find("teach"), std::string::npos);

  const auto decode = run_shell(tnr + " decode " + shell_quote(tnr::test::monterey_pcap().string()) + " --out " +
                                shell_quote((work / "scans").string()) + " --json");
  ASSERT_EQ(decode.exit_code, 0) << decode.err;
  const auto d = nlohmann::json::parse(decode.out);  // as the source build decodes it (Cli.DecodeWritesOneCsvPerScanAndReportsJson)
  EXPECT_EQ(d["data_packets"], 2702);
  EXPECT_EQ(d["scans"], 19);
  EXPECT_TRUE(fs::exists(work / "scans/scan_000000.csv"));

  const auto sim = run_shell(tnr + " sim --world hallway --pass teach --seconds 4 --out " + shell_quote((work / "teach").string()));
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  const auto teach = run_shell(tnr + " teach --lidar " + shell_quote("pcap://" + (work / "teach/lidar.pcap").string()) +
                               " --base " + shell_quote("candump://" + (work / "teach/base.candump").string()) + " --out " +
                               shell_quote((work / "dense.tnrmap").string()) + " --json");
  ASSERT_EQ(teach.exit_code, 0) << teach.err;
  EXPECT_GT(nlohmann::json::parse(teach.out)["nodes"].get<int>(), 1) << teach.out;
  EXPECT_TRUE(fs::exists(work / "dense.tnrmap"));
}

TEST_F(Package, InstallsReinstallsRemovesAndPurgesAsDpkgDoesOnTheRobot) {
  // dpkg -i, -i again, -r, -P in an overlay of this machine's root (overlay_install.sh: the real
  // root is not written), so the maintainer scripts run for real.
  TempDir scratch;
  const auto r = run_shell("sh " + shell_quote(std::string(TNR_PACKAGE_TEST_DIR) + "/overlay_install.sh") + " " +
                           shell_quote(b().deb.file.string()) + " " + shell_quote(scratch.path().string()) + " " +
                           shell_quote(tnr::test::monterey_pcap().string()));
  if (r.exit_code == 77) GTEST_SKIP() << "no overlay root here (needs root, unshare and overlayfs mounts)";
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  std::map<std::string, std::string> facts;
  std::istringstream lines(r.out);
  for (std::string line; std::getline(lines, line);)
    if (const auto eq = line.find('='); eq != std::string::npos) facts[line.substr(0, eq)] = line.substr(eq + 1);
  // The system user, no login; the state folders and the status socket's its own, closed to others.
  EXPECT_EQ(facts["passwd"], "/var/lib/tnr:/usr/sbin/nologin");
  EXPECT_EQ(facts["group"], "tnr");
  for (const char* d : {"/var/lib/tnr", "/var/lib/tnr/maps", "/var/lib/tnr/teach", "/var/lib/tnr/runs", "/run/tnr"})
    EXPECT_EQ(facts[std::string("dir ") + d], "tnr:tnr 750") << d;
  // An installed /etc/tnr is what tnr reads without TNR_CONFIG_DIR.
  EXPECT_EQ(facts["decode with a bad /etc/tnr"], "tnr decode: /etc/tnr/hdl32e.yaml: bogus_key: unknown key");
  // A reinstall keeps an operator's conffile edit and folder mode.
  EXPECT_EQ(facts["tnr.env after reinstall"], "# an operator's line");
  EXPECT_EQ(facts["maps mode after reinstall"], "770");
  // Remove keeps the configuration; purge takes it, but not a folder with a map in it.
  EXPECT_EQ(facts["removed: binary"], "none");
  EXPECT_NE(facts["removed: etc"].find("tnr.env"), std::string::npos) << facts["removed: etc"];
  EXPECT_EQ(facts["purged: etc"], "none");
  EXPECT_EQ(facts["purged: maps"], "route.tnrmap ");
  EXPECT_EQ(facts["purged empty: state"], "none");
}

TEST_F(Package, LintianReportsNoError) {
  if (!tnr::test::have_program("lintian")) GTEST_SKIP() << "lintian is not installed (Debian package lintian)";
  const auto r = run_shell("lintian --no-cfg " + shell_quote(b().deb.file.string()));
  std::cout << "lintian (exit " << r.exit_code << "):\n" << r.out << r.err;  // the warnings, for the log
  EXPECT_EQ(r.exit_code, 0);  // lintian fails on an error tag, and when it cannot check at all
  std::istringstream lines(r.out);
  for (std::string line; std::getline(lines, line);) EXPECT_NE(line.rfind("E: ", 0), 0u) << line;
}

}  // namespace
