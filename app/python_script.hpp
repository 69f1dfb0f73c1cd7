// The Python layer beside the engine (plots, statistics): finds one of the project's scripts and
// runs it with Debian's interpreter, which has numpy, scipy, pandas, statsmodels and matplotlib.
#pragma once

#include <string>
#include <vector>

namespace flowarrest::app {

// Runs python/<script> with `args` and returns its exit status. The script is looked for in
// $<env_override> (if set), beside the installed program (share/flowarrest/python), beside the
// build tree's program, and in the source tree. The interpreter: `python` if given, else
// $FLOWARREST_PYTHON, else /usr/bin/python3. Throws InputError when either is missing.
int run_python_script(const std::string& script, const std::string& env_override,
                      const std::vector<std::string>& args, const std::string& python);

}  // namespace flowarrest::app
