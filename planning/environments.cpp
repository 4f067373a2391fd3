// --env name resolution: the shipped environments, the real maps, any .yaml (see environments.hpp).
#include "planning/environments.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <system_error>

namespace commap::planning {

namespace {

namespace fs = std::filesystem;

std::string exe_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : exe.parent_path().string();
}

bool path_exists(const fs::path& p) {
  std::error_code ec;
  return fs::exists(p, ec);
}

// Paths inside the working directory are shown relative to it (shorter, and the same on every
// machine); others as found.
std::string shown(const fs::path& p) {
  std::error_code ec;
  const fs::path cwd = fs::current_path(ec);
  if (!ec) {
    const fs::path abs = fs::absolute(p, ec).lexically_normal();
    if (!ec) {
      const fs::path rel = abs.lexically_relative(cwd);
      if (!rel.empty() && *rel.begin() != "..") return rel.string();
    }
  }
  return p.lexically_normal().string();
}

}  // namespace

Result<std::string> find_env_dir() {
  std::vector<fs::path> tried;
  if (const char* env = std::getenv("COMMAP_ENV_DIR"); env != nullptr && *env != '\0') {
    tried.emplace_back(env);
  }
  if (const std::string d = exe_dir(); !d.empty()) tried.push_back(fs::path(d) / ".." / "planning" / "envs");
  tried.push_back(fs::path("planning") / "envs");
  for (const fs::path& p : tried) {
    if (path_exists(p / "office.yaml")) return shown(p);
  }
  std::string msg = "cannot find the environment folder planning/envs (with office.yaml); looked in:";
  for (const fs::path& p : tried) msg += " " + p.lexically_normal().string();
  msg += " (set COMMAP_ENV_DIR to the folder)";
  return Error{msg};
}

Result<std::string> resolve_environment(std::string_view name_or_path) {
  const std::string name(name_or_path);
  if (name.size() > 5 && name.compare(name.size() - 5, 5, ".yaml") == 0) return name;
  if (name == "office" || name == "cluttered") {
    auto dir = find_env_dir();
    if (!dir.ok()) return dir.error();
    return (fs::path(dir.value()) / (name + ".yaml")).string();
  }
  if (name == "willow" || name == "grass") {
    const std::string file = name == "willow" ? "willow-full.yaml" : "grass.yaml";
    std::vector<fs::path> tried;
    if (const char* env = std::getenv("COMMAP_SHARED_MAPS"); env != nullptr && *env != '\0') {
      tried.emplace_back(env);
    }
    if (auto dir = find_env_dir(); dir.ok()) {
      tried.push_back(fs::path(dir.value()) / ".." / ".." / ".." / "shared" / "maps");
    }
    tried.push_back(fs::path("..") / "shared" / "maps");
    for (const fs::path& p : tried) {
      if (path_exists(p / file)) return shown(p / file);
    }
    std::string msg = "environment '" + name + "': " + file + " not found; looked in:";
    for (const fs::path& p : tried) msg += " " + p.lexically_normal().string();
    msg += " (set COMMAP_SHARED_MAPS to the folder that holds it)";
    return Error{msg};
  }
  return Error{"unknown environment '" + name + "': expected one of " + kEnvironmentNames +
               ", or a map file ending in .yaml"};
}

Result<LoadedMap> load_environment(std::string_view name_or_path) {
  auto path = resolve_environment(name_or_path);
  if (!path.ok()) return path.error();
  return load_map(path.value());
}

}  // namespace commap::planning
