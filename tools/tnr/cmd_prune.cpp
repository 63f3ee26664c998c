// Placeholder: `tnr prune` lands with issue 7.
#include "tnr/cli_support.hpp"

namespace tnr::tools {
void add_prune_command(CLI::App&, CommandList&) {}
}  // namespace tnr::tools
