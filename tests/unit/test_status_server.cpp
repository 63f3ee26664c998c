// StatusServer: one JSON line per connection on a real Unix socket, mode 0660; a stale socket
// a killed tnr left is replaced, a live one (another tnr answering) and a file that is not a
// socket are left alone; the socket goes with the server.
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "runtime/status_server.hpp"
#include "test_support.hpp"

namespace {

using tnr::runtime::RunState;
using tnr::runtime::RunStatus;
using tnr::runtime::StatusServer;

std::string ask(const std::string& path) {
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::memcpy(a.sun_path, path.c_str(), path.size() + 1);
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    return {};
  }
  std::string out;
  char b[1024];
  for (ssize_t n; (n = ::recv(fd, b, sizeof b, 0)) > 0;) out.append(b, static_cast<std::size_t>(n));
  ::close(fd);
  return out;
}

RunStatus repeating_at(std::uint32_t node) {
  RunStatus s;
  s.state = RunState::Stopped;
  s.causes = 1u << 4;  // obstacle
  s.last_stop_reason = 4;
  s.node_index = node;
  s.along_track_m = 12.5;
  s.started_utc_s = 1000.0;
  s.updated_utc_s = 1009.0;
  return s;
}

TEST(StatusServer, AnswersEachConnectionWithTheCurrentStatusAsOneJsonLine) {
  tnr::test::TempDir dir;
  const std::string path = (dir.path() / "tnr.sock").string();
  std::atomic<std::uint32_t> node{3};
  std::string error;
  auto server = StatusServer::open(path, [&] { return repeating_at(node.load()); }, error);
  ASSERT_TRUE(server) << error;
  struct stat st{};
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  EXPECT_TRUE(S_ISSOCK(st.st_mode));
  EXPECT_EQ(st.st_mode & 0777, 0660u);
  const std::string line = ask(path);
  ASSERT_FALSE(line.empty());
  EXPECT_EQ(line.back(), '\n');
  const auto j = nlohmann::json::parse(line);
  EXPECT_EQ(j["state"], "stopped");
  EXPECT_EQ(j["causes"], nlohmann::json::array({"obstacle"}));
  EXPECT_EQ(j["last_stop"], "obstacle");
  EXPECT_EQ(j["node_index"], 3);
  EXPECT_DOUBLE_EQ(j["along_track_m"].get<double>(), 12.5);
  EXPECT_EQ(j["pid"].get<long>(), static_cast<long>(::getpid()));
  node = 4;
  EXPECT_EQ(nlohmann::json::parse(ask(path))["node_index"], 4);
  EXPECT_EQ(server->served(), 2u);
  server.reset();
  EXPECT_FALSE(std::filesystem::exists(path));  // gone with the server
}

TEST(StatusServer, ReplacesAStaleSocketButNotALiveOneOrAFile) {
  tnr::test::TempDir dir;
  const std::string path = (dir.path() / "tnr.sock").string();
  {  // a socket bound and closed without unlink: what a killed tnr leaves
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::memcpy(a.sun_path, path.c_str(), path.size() + 1);
    const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
    ASSERT_EQ(::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a), 0);
    ::close(fd);
  }
  std::string error;
  auto first = StatusServer::open(path, [] { return RunStatus{}; }, error);
  ASSERT_TRUE(first) << error;
  auto second = StatusServer::open(path, [] { return RunStatus{}; }, error);
  EXPECT_FALSE(second);
  EXPECT_NE(error.find("another tnr answers"), std::string::npos) << error;
  EXPECT_FALSE(ask(path).empty());  // the first still answers
  first.reset();
  std::ofstream(path) << "not a socket";
  EXPECT_FALSE(StatusServer::open(path, [] { return RunStatus{}; }, error));
  EXPECT_NE(error.find("not a socket"), std::string::npos) << error;
  EXPECT_TRUE(std::filesystem::is_regular_file(path));  // left as it was
}

TEST(StatusServer, TheSocketPlaceFollowsTheEnvironmentAndNoneTurnsItOff) {
  ::setenv("TNR_STATUS_SOCKET", "/tmp/x/tnr.sock", 1);
  EXPECT_EQ(tnr::runtime::default_status_socket(), "/tmp/x/tnr.sock");
  ::setenv("TNR_STATUS_SOCKET", "none", 1);
  EXPECT_EQ(tnr::runtime::default_status_socket(), "");
  ::unsetenv("TNR_STATUS_SOCKET");
  ::setenv("RUNTIME_DIRECTORY", "/run/tnr:/run/other", 1);
  EXPECT_EQ(tnr::runtime::default_status_socket(), "/run/tnr/tnr.sock");
  ::unsetenv("RUNTIME_DIRECTORY");
  ::setenv("TNR_STATUS_SOCKET", "none", 1);  // as the suite runs (tests/support/test_environment.cpp)
}

}  // namespace
