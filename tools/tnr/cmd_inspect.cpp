// Placeholder: `tnr inspect` lands with its issue.
#include "tnr/cli_support.hpp"

namespace tnr::tools {
void add_inspect_command(CLI::App&, CommandList&) {}
}  // namespace tnr::tools
