// toml++'s implementation, compiled here with the fuzzing instrumentation: Debian ships toml++ as a
// shared library built without it, so the TOML parser behind parse_config and parse_sweep would
// give libFuzzer no coverage to steer by and ASan nothing to check. The functions defined here take
// the place of the shared library's (an executable's own definitions win at dynamic linking).
// Nothing is copied: this only compiles the installed header in its implementation mode.
#undef TOML_HEADER_ONLY
#define TOML_HEADER_ONLY 0
#define TOML_IMPLEMENTATION
#include <toml++/toml.h>
