// placeholder: being written (tnr base record)
#include "tnr/cli_support.hpp"
namespace tnr::tools {
void add_base_record_command(CLI::App&, CommandList&) {}
}  // namespace tnr::tools
