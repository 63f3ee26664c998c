// tnr: LiDAR teach-and-repeat for a Clearpath Husky with a Velodyne HDL-32E.
// One CLI, git-style subcommands; exit 0 ok, 1 runtime failure, 2 usage or bad input.
#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>

#include "tnr/cli_support.hpp"

int main(int argc, char** argv) {
  using namespace tnr::tools;
  CLI::App app{"tnr: LiDAR teach-and-repeat for a Clearpath Husky with a Velodyne HDL-32E", "tnr"};
  app.set_version_flag("--version", std::string("tnr ") + TNR_VERSION);
  app.require_subcommand(1);
  app.footer("Run `tnr <command> --help` for a command's options.\n"
             "Exit codes: 0 ok, 1 runtime failure, 2 usage or bad input.");

  CommandList commands;
  add_decode_command(app, commands);
  add_record_command(app, commands);
  add_demo_command(app, commands);
  add_odom_command(app, commands);
  add_sim_command(app, commands);
  add_base_command(app, commands);
  add_elevation_command(app, commands);
  add_icp_command(app, commands);
  add_inspect_command(app, commands);
  add_teach_command(app, commands);
  add_prune_command(app, commands);
  add_repeat_command(app, commands);
  add_eval_command(app, commands);
  add_status_command(app, commands);
  add_envelope_command(app, commands);
  add_loopclose_command(app, commands);
  add_map_command(app, commands);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // One line on stderr; the full usage is one `--help` away.
    std::cerr << "tnr: " << readable_range_message(e.what()) << " (see tnr --help)\n";
    return kExitUsage;
  }
  if (const std::string bad = non_finite_option(app); !bad.empty()) {
    for (const Command& c : commands)
      if (c.app->parsed()) return fail(command_name(*c.app), kExitUsage, bad);
    return fail("", kExitUsage, bad);
  }
  for (const Command& c : commands) {
    if (c.app->parsed()) {
      try {
        return c.run();
      } catch (const std::exception& e) {
        return fail(c.app->get_name(), kExitRuntime, e.what());
      }
    }
  }
  return fail("", kExitUsage, "no command given (see tnr --help)");
}
