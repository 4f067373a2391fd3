// Every test binary starts with SIGINT and SIGTERM at their default disposition, whatever it
// inherited. A test runner started in the background of a non-interactive shell (`make test &`,
// nohup, some CI runners) inherits SIGINT ignored, and a program keeps a signal ignored at start
// ignored (as shells do): the tests that interrupt a program with SIGINT would then watch it run
// to its end instead (commap-world sample writing gigabytes, for one).
#include <csignal>

namespace {

const bool kSignalsReset = [] {
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  return true;
}();

}  // namespace
