#include "vloc/util/resources.h"

#include <cstdlib>

#include "vloc/util/file.h"

namespace vloc {
namespace {

std::string Resolve(const std::string& explicit_dir, const char* env_name,
                    const char* configured_default) {
  if (!explicit_dir.empty()) return explicit_dir;
  if (const char* from_env = std::getenv(env_name); from_env != nullptr && *from_env != '\0') {
    return from_env;
  }
  if (configured_default != nullptr && IsDirectory(configured_default)) return configured_default;
  return {};
}

}  // namespace

std::string ResolveModelDir(const std::string& explicit_dir) {
  return Resolve(explicit_dir, "VLOC_MODEL_DIR", VLOC_DEFAULT_MODEL_DIR);
}

std::string ResolveDataDir(const std::string& explicit_dir) {
  return Resolve(explicit_dir, "VLOC_DATA_DIR", VLOC_DEFAULT_DATA_DIR);
}

std::string BuiltInModelDir() { return VLOC_DEFAULT_MODEL_DIR; }

std::string BuiltInDataDir() { return VLOC_DEFAULT_DATA_DIR; }

}  // namespace vloc
