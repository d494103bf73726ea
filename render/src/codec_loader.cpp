#include <dlfcn.h>

#include <filesystem>
#include <stdexcept>
#include <system_error>

#include "codec.hpp"
#include "myxo/executable.hpp"

namespace myxo::render::codec {

namespace {
constexpr const char* kName = "libmyxo_codec.so";

struct Loaded {
  const Api* api = nullptr;
  std::string why;  // each path tried and why it did not serve
};

// Beside the running executable (a copied or installed myxo with its module), then the module
// this build made (MYXO_CODEC_MODULE, its absolute path).
Loaded load() {
  Loaded l;
  const auto refuse = [&](const std::string& path, const std::string& reason) {
    l.why += (l.why.empty() ? "" : ", ") + path + " (" + reason + ")";
  };
  const std::string exe = executable_path();
  std::vector<std::string> paths;
  if (!exe.empty()) paths.push_back((std::filesystem::path(exe).parent_path() / kName).string());
  paths.emplace_back(MYXO_CODEC_MODULE);
  for (const std::string& path : paths) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) {
      refuse(path, "missing");
      continue;
    }
    void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);  // never closed: movies may still be open
    if (!handle) {
      const char* e = ::dlerror();
      refuse(path, e ? e : "dlopen failed");
      continue;
    }
    using Entry = const Api* (*)();
    const auto entry = reinterpret_cast<Entry>(::dlsym(handle, "myxo_codec_api"));
    l.api = entry ? entry() : nullptr;
    if (l.api && l.api->abi == kAbi) return l;
    l.api = nullptr;
    refuse(path, "from another myxo build");
  }
  return l;
}
}  // namespace

const Api& api() {
  static const Loaded loaded = load();  // once, thread-safe
  if (!loaded.api)
    throw std::runtime_error(std::string("cannot load the image and movie encoders ") + kName + ": " + loaded.why);
  return *loaded.api;
}

}  // namespace myxo::render::codec
