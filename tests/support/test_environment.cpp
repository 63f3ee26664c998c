// Linked into every test executable (an object file, so nothing can drop it): before main,
// TNR_CONFIG_DIR is set to this source tree's config/. The `tnr` the tests start inherits it,
// and so does the in-process code that looks up the shipped files, so the suite tests these
// sources' YAML files also on a machine where the package installed others in /etc/tnr, which
// the lookup would otherwise prefer (tools/tnr/config_dir.hpp). It overrides a value already
// set: the tests' expectations are about these files. A test that runs tnr on another
// configuration names it on that command line.
// Likewise TNR_STATUS_SOCKET=none: a tnr a test starts serves no status socket in the
// machine's /run/tnr (where the package made one); the status tests name their own.
#include <cstdlib>

namespace {

struct ShippedConfigForTests {
  ShippedConfigForTests() {
    ::setenv("TNR_CONFIG_DIR", TNR_CONFIG_DIR, 1);
    ::setenv("TNR_STATUS_SOCKET", "none", 1);
  }
};
const ShippedConfigForTests kShippedConfigForTests;

}  // namespace
