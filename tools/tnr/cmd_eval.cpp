// Placeholder: `tnr eval` lands with issue 7.
#include "tnr/cli_support.hpp"

namespace tnr::tools {
void add_eval_command(CLI::App&, CommandList&) {}
}  // namespace tnr::tools
