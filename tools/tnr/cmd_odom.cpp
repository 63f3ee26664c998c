// placeholder: being written (tnr odom)
#include "tnr/cli_support.hpp"
namespace tnr::tools {
void add_odom_command(CLI::App&, CommandList&) {}
}  // namespace tnr::tools
