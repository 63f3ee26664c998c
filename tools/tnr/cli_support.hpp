#pragma once
// Shared plumbing of the `tnr` subcommands: exit codes, one-line errors, registration.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <functional>
#include <initializer_list>
#include <string>
#include <string_view>
#include <vector>

namespace tnr::tools {

// The CLI's exit-code contract (README "Exit codes").
enum ExitCode : int { kExitOk = 0, kExitRuntime = 1, kExitUsage = 2 };

// A subcommand: its CLI11 node and what runs when it was chosen.
struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};
using CommandList = std::vector<Command>;

// Prints "tnr <command>: <reason>" on stderr (one line) and returns `code`.
int fail(std::string_view command, int code, std::string_view reason);
// Prints "tnr <command>: warning: <message>" on stderr (one line).
void warn(std::string_view command, std::string_view message);

// "PATH: error", unless the error already names the path (a map error says which map).
std::string with_path(const std::string& path, const std::string& error);

// Prints `j` on stdout. Bytes that are not UTF-8 (serial noise in a GPRMC sentence, a path) are
// replaced by U+FFFD instead of throwing after the work was written: the exit code stays true.
void print_json(const nlohmann::json& j, int indent = -1);

// The first option given to `app` or a parsed subcommand whose value (or a comma-separated
// field of it) reads whole as a number that is not finite: "nan", "inf", "1e999" (CLI11's range
// checks compare, and NaN compares false, so it passed every one of them), or an unsigned
// count given as negative (CLI11 wraps it). Empty: none.
std::string non_finite_option(CLI::App& app);
// Why `file` cannot be written, or empty: its folder must exist and take a new file, and it
// must not be a folder itself. Commands check their outputs with it before minutes of work.
std::string unwritable(const std::string& file);
// The first of `files` (empty ones skipped) that cannot be written, as unwritable() says.
std::string unwritable_any(std::initializer_list<std::string> files);

// CLI11's range message with its limits readable: "Value -1 not in range 0.000000 to 1797...
// (309 digits)" becomes "Value -1 not in range: at least 0"; "300.000000 to 1200.000000"
// becomes "300 to 1200". Other messages come back unchanged.
std::string readable_range_message(const std::string& message);

// "envelope predict": a subcommand's name with its parents' below the root.
std::string command_name(const CLI::App& app);

// Each subcommand registers itself here (one file per command, cmd_<name>.cpp).
void add_decode_command(CLI::App& root, CommandList& commands);
void add_record_command(CLI::App& root, CommandList& commands);
void add_demo_command(CLI::App& root, CommandList& commands);
void add_odom_command(CLI::App& root, CommandList& commands);
void add_sim_command(CLI::App& root, CommandList& commands);
void add_base_command(CLI::App& root, CommandList& commands);  // tnr base status|drive|record
void add_elevation_command(CLI::App& root, CommandList& commands);
void add_icp_command(CLI::App& root, CommandList& commands);
void add_inspect_command(CLI::App& root, CommandList& commands);
void add_prune_command(CLI::App& root, CommandList& commands);
void add_teach_command(CLI::App& root, CommandList& commands);
void add_repeat_command(CLI::App& root, CommandList& commands);
void add_eval_command(CLI::App& root, CommandList& commands);
void add_status_command(CLI::App& root, CommandList& commands);  // tnr status: a running tnr's state
void add_envelope_command(CLI::App& root, CommandList& commands);  // tnr envelope data|train|predict|eval (seed 001)
void add_loopclose_command(CLI::App& root, CommandList& commands);  // tnr loopclose (seed 002, Section 5)
void add_map_command(CLI::App& root, CommandList& commands);  // tnr map export: the global elevation map (issue #16)
// `tnr base record`, registered under the `base` node by add_base_command.
void add_base_record_command(CLI::App& base, CommandList& commands);

// The directory holding the shipped YAML files: $TNR_CONFIG_DIR, else /etc/tnr when it holds
// hdl32e.yaml, else the source tree's config/ (the rule and why: tnr/config_dir.hpp).
std::string default_config_dir();

// The path a `--config` option names, or the shipped `name` when it was not given.
std::string config_path(const std::string& option, const char* name);

}  // namespace tnr::tools
