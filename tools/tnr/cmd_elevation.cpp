// Placeholder: `tnr elevation` lands with its issue.
#include "tnr/cli_support.hpp"

namespace tnr::tools {
void add_elevation_command(CLI::App&, CommandList&) {}
}  // namespace tnr::tools
