// Placeholder: `tnr icp` lands with its issue.
#include "tnr/cli_support.hpp"

namespace tnr::tools {
void add_icp_command(CLI::App&, CommandList&) {}
}  // namespace tnr::tools
