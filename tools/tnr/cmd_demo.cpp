// tnr demo: the main job on a built-in default. A simulated route (the hallway) is driven twice,
// a teach pass and a repeat pass 0.5 m to the left; then, with the same commands a user runs,
// `tnr teach` makes the dense map, `tnr prune` keeps the nodes that still localise, `tnr repeat`
// localises the repeat pass on the pruned map and `tnr eval` compares it with the ground truth.
// Last, the closed loop: the world served in real time as the robot (`tnr sim --serve`) and
// driven by `tnr repeat --drive` at the same offset, judged against the served ground truth.
// The summary names the folder with the maps, the trajectory and the plots.
// `tnr demo --capture FILE` decodes a real capture instead and prints one line per scan.
#include <fcntl.h>
#include <signal.h>
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <fstream>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <thread>
#include <vector>

#include "tnr/capture_decode.hpp"
#include "tnr/cli_support.hpp"
#include "tnr/base_bus.hpp"
#include "tnr/config/config_file.hpp"
#include "tnr/odom_replay.hpp"
#include "tnr/simulate.hpp"
#include "route_sim.hpp"
#include "world.hpp"

namespace tnr::tools {
namespace {

struct DemoOptions {
  std::string capture;  // empty: the simulated route
  std::string config;
  std::string out;      // empty: a fresh temporary folder (kept, and printed)
  std::string world = "hallway";
  double offset = 0.5;  // the repeat pass, metres to the left of the taught route
  int threads = 2;
  bool json = false;
};

struct ScanLine {
  fw::ScanInfo info;
  std::size_t points = 0;
  double min_z = 0, max_z = 0;
};

class SummarySink final : public drivers::ScanSink {
 public:
  void on_scan(fw::Scan& scan) override {
    ScanLine l{scan.info(), scan.size(), 0, 0};
    if (!scan.empty()) {
      l.min_z = l.max_z = scan.z()[0];
      for (float z : scan.z()) {
        l.min_z = std::min<double>(l.min_z, z);
        l.max_z = std::max<double>(l.max_z, z);
      }
    }
    lines.push_back(l);
  }
  std::vector<ScanLine> lines;
};

int run_capture_demo(const DemoOptions& o) {
  const char* name = "demo";
  LidarSettings settings;
  try {
    settings = load_lidar_settings(config_path(o.config, "hdl32e.yaml"), default_config_dir());
  } catch (const config::ConfigError& e) {
    return fail(name, kExitUsage, e.what());
  }
  SummarySink sink;
  CaptureSummary summary;
  std::string error;
  bool bad_input = false;
  if (!decode_capture(o.capture, settings, 0.0, sink, summary, error, bad_input))
    return fail(name, bad_input ? kExitUsage : kExitRuntime, error);

  if (o.json) {
    nlohmann::json j = to_json(summary);
    j["capture"] = o.capture;
    nlohmann::json scans = nlohmann::json::array();
    for (const ScanLine& l : sink.lines)
      scans.push_back({{"index", l.info.sequence},
                       {"points", l.points},
                       {"complete", l.info.complete()},
                       {"start_time_s", l.info.start_time_s},
                       {"duration_s", l.info.end_time_s - l.info.start_time_s},
                       {"first_azimuth_deg", l.info.first_azimuth * 0.01},
                       {"last_azimuth_deg", l.info.last_azimuth * 0.01},
                       {"gaps", l.info.gaps},
                       {"end", fw::to_string(l.info.end)}});
    j["per_scan"] = scans;
    print_json(j, 2);
    return kExitOk;
  }
  std::printf("tnr demo: decoding %s\n", o.capture.c_str());
  std::printf("(teach, prune and repeat on a simulated route come with the later issues)\n\n");
  std::printf("%5s %8s %9s %10s %9s %9s %9s %5s %6s  %s\n", "scan", "points", "complete", "duration", "az_first",
              "az_last", "z_range", "gaps", "pkts", "ended by");
  for (const ScanLine& l : sink.lines)
    std::printf("%5llu %8zu %9s %8.1fms %8.2f° %8.2f° %8.1fm %5u %6u  %s\n",
                static_cast<unsigned long long>(l.info.sequence), l.points, l.info.complete() ? "yes" : "no",
                (l.info.end_time_s - l.info.start_time_s) * 1e3, l.info.first_azimuth * 0.01,
                l.info.last_azimuth * 0.01, l.max_z - l.min_z, l.info.gaps, l.info.packets, fw::to_string(l.info.end));
  const auto& a = summary.assembler;
  std::printf("\n%llu scans (%llu complete), %llu points from %llu data packets and %llu position packets in %.3f s",
              static_cast<unsigned long long>(a.scans), static_cast<unsigned long long>(a.complete_scans),
              static_cast<unsigned long long>(a.points), static_cast<unsigned long long>(summary.source.data_packets),
              static_cast<unsigned long long>(summary.source.position_packets), summary.seconds);
  std::printf(" (%.1f M points/s)\n", summary.seconds > 0 ? a.points / summary.seconds * 1e-6 : 0.0);
  if (summary.position.nmea_ok > 0) {
    const auto& g = summary.position.gprmc;
    std::printf("GPS: %s fix at %.5f, %.5f, %.1f m/s\n", g.valid_fix ? "valid" : "no", g.latitude_deg,
                g.longitude_deg, g.speed_m_s);
  }
  if (summary.source.truncated) std::printf("warning: %s\n", summary.message.c_str());
  return kExitOk;
}

// One `tnr` subcommand run as a child process (the very same binary), its stdout kept in
// `out_file`: the demo runs exactly the commands a user would, with their contracts.
int run_tnr_step(const std::vector<std::string>& args, const std::filesystem::path& out_file, double& seconds) {
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = ::fork();
  if (pid < 0) return -1;
  if (pid == 0) {
    const int fd = ::open(out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd < 0) ::_exit(127);
    ::dup2(fd, 1);
    ::close(fd);
    std::vector<char*> argv;
    std::string self = "tnr";
    argv.push_back(self.data());
    std::vector<std::string> copy = args;
    for (std::string& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv("/proc/self/exe", argv.data());
    ::_exit(127);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
}

// A UDP port nobody holds now, and the one after it (the served lidar's data and position
// ports): the demo must not take a real sensor's 2368 or another serve's.
int free_udp_port_pair() {
  for (int attempt = 0; attempt < 20; ++attempt) {
    const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
    if (fd < 0) return 0;
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t len = sizeof a;
    int port = 0;
    if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 &&
        ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) == 0)
      port = ntohs(a.sin_port);
    ::close(fd);
    if (port > 0 && port < 65535) {
      const int next = ::socket(AF_INET, SOCK_DGRAM, 0);
      sockaddr_in b = a;
      b.sin_port = htons(static_cast<std::uint16_t>(port + 1));
      const bool ok = next >= 0 && ::bind(next, reinterpret_cast<sockaddr*>(&b), sizeof b) == 0;
      if (next >= 0) ::close(next);
      if (ok) return port;
    }
  }
  return 0;
}

// `tnr sim --serve` as a background child (the robot for the closed-loop step); its stdout in
// `out_file`. Returns the pid, or -1.
pid_t spawn_tnr(const std::vector<std::string>& args, const std::filesystem::path& out_file) {
  const pid_t pid = ::fork();
  if (pid != 0) return pid;
  const int fd = ::open(out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) ::_exit(127);
  ::dup2(fd, 1);
  ::close(fd);
  std::vector<std::string> copy = args;
  std::vector<char*> argv;
  std::string self = "tnr";
  argv.push_back(self.data());
  for (std::string& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  ::execv("/proc/self/exe", argv.data());
  ::_exit(127);
}

nlohmann::json read_json(const std::filesystem::path& file) {
  std::ifstream in(file);
  nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  return j.is_discarded() ? nlohmann::json::object() : j;
}

// The closed loop: the same world served in real time as the robot (`tnr sim --serve`), driven
// by `tnr repeat --drive` on the pruned map at the demo's offset, judged by `tnr eval` against
// the served robot's ground truth.
template <class Step>
int closed_loop_step(const DemoOptions& o, const std::filesystem::path& root, Step& step, nlohmann::json& drive,
                     nlohmann::json& drive_eval, double& seconds) {
  const std::string r = root.string();
  std::error_code ec;
  std::filesystem::remove(root / "served" / "meta.json", ec);
  const int lidar_port = free_udp_port_pair();
  if (lidar_port == 0) return fail("demo", kExitRuntime, "no free UDP port on 127.0.0.1 for the simulated lidar");
  std::vector<std::string> serve = {"sim", "--world", o.world, "--serve", "--seconds", "300", "--lidar-port",
                                    std::to_string(lidar_port), "--base-port", "0", "--out", r + "/served"};
  if (!o.config.empty()) serve.insert(serve.end(), {"--config", o.config});
  const pid_t robot = spawn_tnr(serve, root / "serve.txt");
  if (robot < 0) return fail("demo", kExitRuntime, "cannot start the simulated robot");
  // meta.json appears once it serves; it names the addresses to drive it by.
  nlohmann::json meta;
  for (int i = 0; i < 200 && !meta.contains("base_uri"); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (std::filesystem::exists(root / "served" / "meta.json")) meta = read_json(root / "served" / "meta.json");
  }
  const auto end_robot = [&] {
    ::kill(robot, SIGTERM);
    int status = 0;
    while (::waitpid(robot, &status, 0) < 0 && errno == EINTR) {
    }
  };
  if (!meta.contains("base_uri") || !meta.contains("lidar_uri")) {
    end_robot();
    return fail("demo", kExitRuntime, "the simulated robot did not start serving (see " + (root / "serve.txt").string() + ")");
  }
  std::vector<std::string> args = {"repeat", "--drive", "--map", r + "/pruned.tnrmap", "--lidar", meta["lidar_uri"].get<std::string>(),
                                   "--base", meta["base_uri"].get<std::string>(), "--offset", std::to_string(o.offset), "--out",
                                   r + "/drive_traj.csv", "--json"};
  if (!o.config.empty()) args.insert(args.end(), {"--base-config", o.config});
  const int code = step("drive", args, drive, seconds);
  end_robot();
  if (code) return code;
  double t_eval = 0;
  return step("drive_eval", {"eval", "--traj", r + "/drive_traj.csv", "--map", r + "/pruned.tnrmap", "--truth",
                             r + "/served/groundtruth.csv", "--teach-truth", r + "/teach/groundtruth.csv", "--json"},
              drive_eval, t_eval);
}

int run_demo(const DemoOptions& o) {
  if (!o.capture.empty()) return run_capture_demo(o);
  const char* name = "demo";
  std::filesystem::path root = o.out;
  if (root.empty()) {
    std::string tmpl = (std::filesystem::temp_directory_path() / "tnr-demo-XXXXXX").string();
    if (!::mkdtemp(tmpl.data())) return fail(name, kExitRuntime, "cannot create a temporary folder");
    root = tmpl;
  }
  std::error_code ec;
  std::filesystem::create_directories(root, ec);
  const std::string r = root.string();
  auto step = [&](const char* what, const std::vector<std::string>& args, nlohmann::json& out, double& secs) -> int {
    if (!o.json) std::fprintf(stderr, "tnr demo: %s ...\n", what);
    const std::filesystem::path file = root / (std::string(what) + ".json");
    const int code = run_tnr_step(args, file, secs);
    if (code != 0)
      return fail(name, kExitRuntime, std::string(what) + " failed (exit " + std::to_string(code) + "; its output is in " + file.string() + ")");
    out = read_json(file);
    return kExitOk;
  };
  nlohmann::json sim_teach, sim_repeat, teach, prune, repeat, eval, elevation;
  double t_sim_teach = 0, t_sim_repeat = 0, t_teach = 0, t_prune = 0, t_repeat = 0, t_eval = 0, t_elev = 0;
  const std::string offset = std::to_string(o.offset);
  std::vector<std::string> base_cfg;
  if (!o.config.empty()) base_cfg = {"--base-config", o.config};
  auto with = [](std::vector<std::string> a, const std::vector<std::string>& b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
  };
  if (int c = step("simulate_teach", with({"sim", "--world", o.world, "--pass", "teach", "--out", r + "/teach", "--json"},
                                          o.config.empty() ? std::vector<std::string>{} : std::vector<std::string>{"--config", o.config}),
                   sim_teach, t_sim_teach))
    return c;
  if (int c = step("simulate_repeat", with({"sim", "--world", o.world, "--pass", "repeat", "--offset", offset, "--out", r + "/repeat", "--json"},
                                           o.config.empty() ? std::vector<std::string>{} : std::vector<std::string>{"--config", o.config}),
                   sim_repeat, t_sim_repeat))
    return c;
  if (int c = step("teach", with({"teach", "--lidar", "pcap://" + r + "/teach/lidar.pcap", "--base", "candump://" + r + "/teach/base.candump",
                                  "--out", r + "/dense.tnrmap", "--json"}, base_cfg),
                   teach, t_teach))
    return c;
  if (int c = step("prune", {"prune", r + "/dense.tnrmap", "-o", r + "/pruned.tnrmap", "--threads", std::to_string(o.threads),
                             "--report", r + "/prune_report.json", "--plot", r + "/prune.png", "--json"},
                   prune, t_prune))
    return c;
  if (int c = step("repeat", with({"repeat", "--map", r + "/pruned.tnrmap", "--lidar", "pcap://" + r + "/repeat/lidar.pcap", "--base",
                                   "candump://" + r + "/repeat/base.candump", "--out", r + "/traj.csv", "--json"}, base_cfg),
                   repeat, t_repeat))
    return c;
  if (int c = step("eval", {"eval", "--traj", r + "/traj.csv", "--map", r + "/pruned.tnrmap", "--truth", r + "/repeat/groundtruth.csv",
                            "--teach-truth", r + "/teach/groundtruth.csv", "--json"},
                   eval, t_eval))
    return c;
  if (int c = step("elevation", {"elevation", "--scan", "pcap://" + r + "/teach/lidar.pcap#50", "--out", r + "/elevation.csv", "--png",
                                 r + "/elevation.png", "--json"},
                   elevation, t_elev))
    return c;
  nlohmann::json drive, drive_eval;
  double t_drive = 0;
  if (int c = closed_loop_step(o, root, step, drive, drive_eval, t_drive)) return c;

  if (o.json) {
    nlohmann::json j = {{"world", o.world},
                        {"offset_m", o.offset},
                        {"out", r},
                        {"simulate", {{"teach", sim_teach}, {"repeat", sim_repeat}}},
                        {"teach", teach},
                        {"prune", prune},
                        {"repeat", repeat},
                        {"eval", eval},
                        {"elevation", elevation},
                        {"drive", drive},
                        {"drive_eval", drive_eval},
                        {"seconds", {{"simulate", t_sim_teach + t_sim_repeat}, {"teach", t_teach}, {"prune", t_prune}, {"repeat", t_repeat},
                                     {"drive", t_drive}}}};
    print_json(j, 2);
    return kExitOk;
  }
  auto num = [](const nlohmann::json& j, const char* k) { return j.contains(k) && j[k].is_number() ? j[k].get<double>() : 0.0; };
  std::printf("\ntnr demo: teach, prune and repeat on the simulated %s route (files in %s)\n\n", o.world.c_str(), r.c_str());
  std::printf("  simulate  teach pass %.1f m, repeat pass %.2f m to the left      (%.1f s)\n", num(sim_teach, "distance_m"), o.offset,
              t_sim_teach + t_sim_repeat);
  std::printf("  teach     %.0f scans -> %.0f nodes over %.1f m, ICP accepted %.0f, %.1f ms per scan   (%.1f s)\n", num(teach, "scans"),
              num(teach, "nodes"), num(teach, "route_length_m"), num(teach, "icp_accepted"), num(teach, "scan_ms_mean"), t_teach);
  std::printf("  prune     %.0f -> %.0f nodes (%.1f %% kept), spacing %.2f -> %.2f m, %.0f ICP calls   (%.1f s)\n", num(prune, "nodes_before"),
              num(prune, "nodes_after"), 100 * num(prune, "fraction_kept"), num(prune, "spacing_before_m"), num(prune, "spacing_after_m"),
              num(prune, "icp_calls"), t_prune);
  std::printf("  repeat    %.0f scans, %.1f %% localised (%.0f lost), %.1f ms per scan (max %.1f)   (%.1f s)\n", num(repeat, "scans"),
              100 * num(repeat, "localised_fraction"), num(repeat, "lost"), num(repeat, "scan_ms_mean"), num(repeat, "scan_ms_max"), t_repeat);
  std::printf("  eval      cross-track error mean %.3f m, max %.3f m (true offset %.3f m); pose error vs node mean %.3f m, max %.3f m; %.0f wrong\n",
              num(eval, "cross_track_error_mean_m"), num(eval, "cross_track_error_max_m"), num(eval, "true_cross_track_mean_m"),
              num(eval, "position_error_mean_m"), num(eval, "position_error_max_m"), num(eval, "wrong"));
  std::printf("  drive     closed loop on the served %s at %.2f m: %s, %.1f m driven, %zu stops; true offset mean %.3f m "
              "(localisation's cross-track error mean %.3f m); scan->pose p99 %.1f ms, %.1f Hz commands   (%.1f s)\n",
              o.world.c_str(), o.offset, drive.value("completed", false) ? "route completed" : "NOT completed", num(drive, "distance_m"),
              drive.contains("stops") ? drive["stops"].size() : std::size_t{0}, num(drive_eval, "true_cross_track_mean_m"),
              num(drive_eval, "cross_track_error_mean_m"), num(drive, "scan_to_pose_ms_p99"), num(drive, "command_hz"), t_drive);
  std::printf("\n  plots: %s/prune.png (kept and dropped nodes), %s/elevation.png (the elevation map of one teach scan)\n", r.c_str(), r.c_str());
  std::printf("  trajectory: %s/traj.csv; maps: %s/dense.tnrmap, %s/pruned.tnrmap\n", r.c_str(), r.c_str(), r.c_str());
  return kExitOk;
}

}  // namespace

void add_demo_command(CLI::App& root, CommandList& commands) {
  auto o = std::make_shared<DemoOptions>();
  CLI::App* app = root.add_subcommand("demo", "Run the main job on the built-in default and print a summary");
  app->add_option("--capture", o->capture, "Decode this real capture instead (e.g. " TNR_DEMO_CAPTURE ")");
  app->add_option("--world", o->world, "The simulated world")->capture_default_str();
  app->add_option("--offset", o->offset, "The repeat pass's lateral offset from the taught route (m, left +)")->capture_default_str();
  app->add_option("--threads", o->threads, "Threads for prune")->capture_default_str();
  app->add_option("--out", o->out, "Where the passes' files go (default: a new temporary folder)");
  app->add_option("--config", o->config, "With --capture: lidar settings YAML; else base settings YAML");
  app->add_flag("--json", o->json, "Print the summary as JSON");
  commands.push_back({app, [o] { return run_demo(*o); }});
}

}  // namespace tnr::tools
