// placeholder: being written (tnr base)
#include "tnr/cli_support.hpp"
namespace tnr::tools {
void add_base_command(CLI::App&, CommandList&) {}
}  // namespace tnr::tools
