#include "python_script.hpp"

#include <spawn.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <stdexcept>

#include "core/errors.hpp"

extern char** environ;

namespace flowarrest::app {
namespace {
namespace fs = std::filesystem;

std::vector<fs::path> script_candidates(const std::string& script, const std::string& env) {
  std::vector<fs::path> c;
  if (const char* path = std::getenv(env.c_str())) c.emplace_back(path);
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    c.push_back(exe.parent_path().parent_path() / "share/flowarrest/python" / script);
    c.push_back(exe.parent_path() / "python" / script);
  }
#ifdef FLOWARREST_SOURCE_DIR
  c.push_back(fs::path(FLOWARREST_SOURCE_DIR) / "python" / script);
#endif
  return c;
}

int run_process(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ) != 0) {
    throw InputError("python", args[0], "cannot be started");
  }
  int status = 0;
  if (waitpid(pid, &status, 0) < 0) throw std::runtime_error("waiting for " + args[1] + " failed");
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

}  // namespace

int run_python_script(const std::string& script, const std::string& env_override,
                      const std::vector<std::string>& args, const std::string& python_option) {
  fs::path found;
  std::string searched;
  for (const fs::path& p : script_candidates(script, env_override)) {
    searched += "\n  " + p.string();
    std::error_code ec;
    if (fs::is_regular_file(p, ec)) {
      found = p;
      break;
    }
  }
  if (found.empty()) {
    throw InputError("script", script,
                     "not found; looked at:" + searched + "\n(set " + env_override +
                         " to the path of python/" + script + ")");
  }
  std::string python = python_option;
  if (python.empty()) {
    const char* env = std::getenv("FLOWARREST_PYTHON");
    python = env ? env : "/usr/bin/python3";
  }
  std::error_code ec;
  if (!fs::exists(python, ec)) {
    throw InputError("python", python,
                     "not found (install Debian's python3-numpy, python3-scipy, python3-pandas, "
                     "python3-statsmodels and python3-matplotlib, or set FLOWARREST_PYTHON)");
  }
  std::vector<std::string> argv = {python, found.string()};
  argv.insert(argv.end(), args.begin(), args.end());
  return run_process(argv);
}

}  // namespace flowarrest::app
