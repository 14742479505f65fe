#include "graspkit/nets/model_lookup.h"

#include <cstdlib>
#include <system_error>

#include "graspkit/core/error.h"

namespace graspkit::nets {

ModelSearch DefaultModelSearch(const std::string& flag) {
  ModelSearch search;
  search.explicit_model = flag;
  if (const char* env = std::getenv("GRASPKIT_MODEL")) search.env_model = env;
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    search.candidates.push_back(exe.parent_path().parent_path() / "share" / "graspkit" / "models" / "default.pt");
  }
#ifdef GRASPKIT_SOURCE_DIR
  search.candidates.push_back(std::filesystem::path(GRASPKIT_SOURCE_DIR) / "models" / "default.pt");
#endif
  return search;
}

std::filesystem::path ResolveModelPath(const ModelSearch& search) {
  std::error_code ec;
  if (!search.explicit_model.empty()) return search.explicit_model;
  if (search.env_model && !search.env_model->empty()) {
    const std::string& env = *search.env_model;
    GRASPKIT_CHECK_DATA(std::filesystem::is_regular_file(env, ec), "GRASPKIT_MODEL=", env, ": no such file");
    return env;
  }
  std::string tried;
  for (const auto& c : search.candidates) {
    if (std::filesystem::is_regular_file(c, ec)) return c;
    tried += " " + c.string();
  }
  throw DataError("no model given and no default model found (tried $GRASPKIT_MODEL and" + tried +
                  "); pass --model or train one with `graspkit train`");
}

std::filesystem::path ResolveModelPath(const std::string& flag) { return ResolveModelPath(DefaultModelSearch(flag)); }

std::filesystem::path ResolveModelFile(const std::string& flag) {
  const std::filesystem::path model = ResolveModelPath(flag);
  if (!std::filesystem::is_regular_file(model))
    throw DataError("--model: no such model file: " + model.string());
  return model;
}

}  // namespace graspkit::nets
